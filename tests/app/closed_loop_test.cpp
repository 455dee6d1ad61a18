// The control half of a run (app/pipeline/closed_loop.h): between two perception hand-offs
// the controller's goal is the track predicted to each tick, up to the tracker's
// extrapolation horizon; past lost_after_s the target is lost and hold_last keeps the goal.
#include <gtest/gtest.h>

#include <string>

#include "pointguard/app/pipeline/closed_loop.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace pointguard::app {
namespace {

using Eigen::Vector3d;

control::RobotModel Humanoid() {
  return robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml");
}

// A frame that sights the right hand's target at p [m], moving at v [m/s], at t = 0, sigma 1 mm.
TargetHandoff SightedRightTarget(const Vector3d& p, const Vector3d& v) {
  TargetHandoff handoff;
  handoff.has_track[0] = true;
  perception::TargetTrack& track = handoff.tracks[0];
  track.initialized = true;
  track.visible = true;
  track.t_ns = 0;
  track.x << p, v;
  track.P.setIdentity();
  track.P *= 1e-6;
  return handoff;
}

TEST(ClosedLoop, TheGoalFollowsTheTracksPredictionAtEveryTickUntilTheHorizon) {
  const control::RobotModel model = Humanoid();
  const control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  perception::TrackerSettings tracking;
  tracking.max_coast_sigma_m = 1e9;  // the time bounds alone (the sigma bound: below)
  ClosedLoop loop(model, config, tracking, LostTargetPolicy::kHoldLast, model.rest_configuration(), false, std::nullopt);

  const Vector3d p0(0.30, -0.20, 0.90), v(0.0, 0.10, -0.05);  // m, m/s, in F = W
  loop.Deliver(SightedRightTarget(p0, v), 0);

  const std::int64_t dt_ns = 5'000'000;
  const auto horizon_ns = static_cast<std::int64_t>(tracking.max_extrapolation_s * 1e9);
  const auto lost_ns = static_cast<std::int64_t>(tracking.lost_after_s * 1e9);
  const Vector3d at_horizon = p0 + tracking.max_extrapolation_s * v;
  for (std::int64_t tick = 1; tick <= 160; ++tick) {  // 0.8 s: past the horizon, then lost
    const std::int64_t t_ns = tick * dt_ns;
    loop.Tick(tick, t_ns, 0);
    const Vector3d goal = loop.controller().target(control::Hand::kRight);
    if (t_ns == lost_ns) continue;  // the boundary itself is floating-point's call
    if (t_ns < lost_ns) {
      const double ahead_s = static_cast<double>(std::min(t_ns, horizon_ns)) * 1e-9;
      EXPECT_LT((goal - (p0 + ahead_s * v)).norm(), 1e-12) << "tick " << tick;
      EXPECT_NE(loop.track_state()[0], perception::TrackState::kLost) << "tick " << tick;
    } else {
      EXPECT_EQ(loop.track_state()[0], perception::TrackState::kLost) << "tick " << tick;
      EXPECT_LT((goal - at_horizon).norm(), 1e-12) << "hold_last keeps the last goal; tick " << tick;
    }
  }
}

// An unseen target's prediction reaches the controller only while its position sigma is within
// the tracker's max_coast_sigma_m; past it the controller sees the target lost and holds.
TEST(ClosedLoop, ATargetWhosePredictionIsNoLongerTrustedIsHandedOnAsLost) {
  const control::RobotModel model = Humanoid();
  const control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  const perception::TrackerSettings tracking;  // the default bound
  ClosedLoop loop(model, config, tracking, LostTargetPolicy::kHoldLast, model.rest_configuration(), false, std::nullopt);
  TargetHandoff handoff = SightedRightTarget(Vector3d(0.30, -0.20, 0.90), Vector3d(0.0, 0.10, -0.05));
  perception::TargetTrack& track = handoff.tracks[0];
  loop.Deliver(handoff, 0);
  // Sighted in the latest frame, it only ages between frames (latency): never lost early.
  for (std::int64_t tick = 1; tick <= 100; ++tick) {
    loop.Tick(tick, tick * 5'000'000, 0);
    ASSERT_NE(loop.track_state()[0], perception::TrackState::kLost) << "tick " << tick;
  }
  // A frame that does not sight it: the prediction is handed on only while trusted.
  track.visible = false;
  loop.Deliver(handoff, 100 * 5'000'000);
  bool lost = false;
  for (std::int64_t tick = 101; tick <= 200 && !lost; ++tick) {
    const std::int64_t t_ns = tick * 5'000'000;
    loop.Tick(tick, t_ns, 0);
    const perception::TrackedTarget predicted = perception::PredictTrack(track, tracking, t_ns);
    lost = loop.track_state()[0] == perception::TrackState::kLost;
    // PredictTrack reports a lost target at its last sighting (with that sighting's sigma), so
    // the state says when the bound was passed; every prediction handed on is within it.
    EXPECT_EQ(lost, predicted.state == perception::TrackState::kLost) << "tick " << tick;
    if (!lost) {
      EXPECT_LE(predicted.position_sigma_m, tracking.max_coast_sigma_m) << "tick " << tick;
    }
  }
  EXPECT_TRUE(lost) << "lost well before lost_after_s";
}

}  // namespace
}  // namespace pointguard::app
