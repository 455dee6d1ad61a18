#include "pointguard/app/dds/perception_node.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>

#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/perception/frame_source.h"

namespace pointguard::app::dds {
namespace {

using SteadyClock = std::chrono::steady_clock;

TargetSample ToSample(const perception::TrackedTarget& target, std::int64_t now_ns) {
  TargetSample sample;
  sample.id = static_cast<std::uint32_t>(target.id);
  sample.hand = target.hand == datasets::Hand::kLeft ? Hand::kLeft : Hand::kRight;
  sample.p_BT = target.p_BT;
  sample.v_BT = target.v_BT;
  sample.visible = target.visible;
  sample.stale_age = target.age_s;
  sample.stamp_ns = now_ns - static_cast<std::int64_t>(std::llround(target.age_s * 1e9));
  return sample;
}

}  // namespace

PerceptionNodeReport RunPerceptionNode(const PerceptionNodeOptions& options, std::FILE* log) {
  if (!(options.speed > 0.0)) {
    throw std::runtime_error("--speed: " + std::to_string(options.speed) + " must be > 0");
  }
  if (!(options.duration >= 0.0)) {
    throw std::runtime_error("--duration: " + std::to_string(options.duration) + " must be >= 0");
  }
  perception::ValidateTargetPerceptionSettings(options.settings);
  Participant participant(options.domain_id, options.config);
  StatePublisherConfig publisher_config;
  publisher_config.publish_robot_state = false;  // the control node owns it
  StatePublisher publisher(participant, publisher_config);

  PerceptionNodeReport report;
  const auto start = SteadyClock::now();
  const auto end = start + std::chrono::duration_cast<SteadyClock::duration>(
                               std::chrono::duration<double>(options.duration));
  auto finished = [&] {
    return StopRequested() || (options.duration > 0.0 && SteadyClock::now() >= end);
  };
  TargetsSample sample;
  datasets::StereoFrame frame;
  do {
    perception::DatasetFrameSource source(options.dataset);
    const auto& targets = source.reader().targets();
    if (!targets) {
      throw std::runtime_error(options.dataset.string() + ": no mav0/targets0/sensor.yaml: nothing to track");
    }
    perception::TargetPerception perception(source.rig(), *targets, options.settings);
    if (report.passes == 0) {
      std::fprintf(log, "perception-node: %s, %zu targets, domain %u, %s\n", source.description().c_str(),
                   targets->targets.size(), options.domain_id, Describe(options.config).c_str());
      std::fflush(log);
    }
    ++report.passes;
    const auto pass_start = SteadyClock::now();
    std::int64_t first_t_ns = -1;
    for (;;) {
      if (finished()) break;
      const perception::FrameStatus status = source.Next(frame);
      if (status == perception::FrameStatus::kEnd) break;
      if (status == perception::FrameStatus::kDropped) {
        ++report.dropped_frames;
        continue;
      }
      if (first_t_ns < 0) first_t_ns = frame.t_ns;
      const double offset_s = static_cast<double>(frame.t_ns - first_t_ns) * 1e-9 / options.speed;
      std::this_thread::sleep_until(pass_start + std::chrono::duration_cast<SteadyClock::duration>(
                                                     std::chrono::duration<double>(offset_s)));
      const perception::PerceptionFrame& result = perception.Process(frame);
      ++report.frames;
      const std::int64_t now_ns = WallClockNs();
      sample.stamp_ns = now_ns;
      sample.count = 0;
      for (const auto& target : result.targets) {
        if (target.state == perception::TrackState::kLost || sample.count == TargetsSample::kCapacity) continue;
        sample.targets[sample.count++] = ToSample(target, now_ns);
      }
      publisher.PushTargets(sample);
    }
  } while (options.loop && !finished());
  publisher.Flush(1'000'000'000);
  report.published = publisher.stats();
  return report;
}

}  // namespace pointguard::app::dds
