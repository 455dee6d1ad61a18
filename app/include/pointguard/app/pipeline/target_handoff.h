#pragma once
// What perception hands the control thread: plain data, fixed size, so that it crosses the
// real-time run's lock-free queue and is recorded in inputs.csv without allocating.
#include <array>
#include <cstdint>

#include <Eigen/Geometry>

#include "pointguard/control/controller.h"
#include "pointguard/perception/tracker.h"

namespace pointguard::app {

// One perception result as the control thread receives it.
// Invariant: has_track[h] => tracks[h].hand is hand h; X_WF is the tracking frame in W.
struct TargetHandoff {
  std::int64_t capture_ns = 0;  // [ns] the frame's capture time
  std::int64_t frame_index = 0;
  std::array<bool, control::kNumHands> has_track{};
  std::array<perception::TargetTrack, control::kNumHands> tracks{};  // right, left
  Eigen::Isometry3d X_WF = Eigen::Isometry3d::Identity();
};

}  // namespace pointguard::app
