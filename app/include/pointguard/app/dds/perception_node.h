#pragma once
// `pointguard perception-node`: the perception half of the two-process deployment.
//
// Runs the stereo AprilTag perception (TargetPerception: detection, triangulation,
// tracking) over a recorded dataset, paced at the dataset's own timestamps in real time,
// and publishes every tracked target on rt/pointguard/targets and each hand's target on
// rt/pointguard/target_right|left. Stamps are wall-clock time: a target's stamp is the time
// of its last sighting, so a consumer's staleness check sees what the tracker sees.
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/perception/target_perception.h"

namespace pointguard::app::dds {

struct PerceptionNodeOptions {
  std::uint32_t domain_id = 0;
  DomainConfig config;
  std::filesystem::path dataset;  // ASL/EuRoC layout with targets0/sensor.yaml
  bool loop = false;              // start over at the end (a fresh tracker each pass)
  double speed = 1.0;             // playback speed: 2 plays twice as fast
  double duration = 0.0;          // [s]; 0: to the end of the dataset (or forever with loop)
  perception::TargetPerceptionSettings settings;
};

struct PerceptionNodeReport {
  std::int64_t frames = 0;          // processed
  std::int64_t dropped_frames = 0;  // the source could not deliver
  std::int64_t passes = 0;          // times through the dataset
  StatePublisherStats published;
};

PerceptionNodeReport RunPerceptionNode(const PerceptionNodeOptions& options, std::FILE* log);

}  // namespace pointguard::app::dds
