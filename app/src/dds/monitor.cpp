#include "pointguard/app/dds/monitor.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace pointguard::app::dds {
namespace {

using SteadyTime = std::chrono::steady_clock::time_point;

std::string Seconds(std::int64_t stamp_ns) {
  std::ostringstream text;
  text.setf(std::ios::fixed);
  text.precision(3);
  text << static_cast<double>(stamp_ns) * 1e-9;
  return text.str();
}

std::string Point(const Eigen::Vector3d& p) {
  std::ostringstream text;
  text.setf(std::ios::fixed);
  text.precision(3);
  text << "(" << p.x() << ", " << p.y() << ", " << p.z() << ")";
  return text.str();
}

// The wire value as received: a hand the gate would reject prints as "hand?".
const char* WireHandName(Hand hand) {
  switch (hand) {
    case Hand::kRight: return "right";
    case Hand::kLeft: return "left";
  }
  return "hand?";
}

std::string Format(const JointStateSample& s, const std::vector<std::string>& names) {
  std::ostringstream text;
  text << "t=" << Seconds(s.stamp_ns) << " joints=" << s.joint_count;
  text.precision(4);
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(s.joint_count, 4); ++i) {
    text << " " << (i < names.size() ? names[i] : "?") << "=" << s.position[i];
  }
  if (s.joint_count > 4) text << " ...";
  return text.str();
}

std::string Format(const PointStampedSample& s, const std::vector<std::string>&) {
  return "t=" + Seconds(s.stamp_ns) + " p_BT=" + Point(s.p_BT);
}

std::string Format(const TargetsSample& s, const std::vector<std::string>&) {
  std::ostringstream text;
  text << "t=" << Seconds(s.stamp_ns) << " targets=" << s.count;
  for (std::uint32_t i = 0; i < std::min<std::uint32_t>(s.count, TargetsSample::kCapacity); ++i) {
    const TargetSample& t = s.targets[i];
    text << " [id " << t.id << " " << WireHandName(t.hand) << " p_BT=" << Point(t.p_BT)
         << (t.visible ? " visible" : " hidden") << " age=" << t.stale_age << "s]";
  }
  return text.str();
}

std::string Format(const CollisionStatusSample& s, const std::vector<std::string>& names) {
  auto name = [&](std::uint16_t i) { return i < names.size() ? names[i] : std::string("?"); };
  static constexpr const char* kZones[] = {"green", "yellow", "orange"};
  const auto zone = static_cast<std::size_t>(s.zone);
  std::ostringstream text;
  text << "t=" << Seconds(s.stamp_ns) << " closest=" << name(s.closest.segment_a) << "/"
       << name(s.closest.segment_b) << " d=" << s.closest.distance << " f=" << s.blending
       << " F=" << s.virtual_force << " zone=" << (zone < 3 ? kZones[zone] : "?")
       << " yellow_pairs=" << s.yellow_count;
  return text.str();
}

std::string Format(const CommandSample& s, const std::vector<std::string>&) {
  static constexpr const char* kKinds[] = {
      "enable_occlusion_avoidance", "disable_occlusion_avoidance", "attach_object",
      "detach_object", "set_avoidance_mode", "set_manual_target", "clear_manual_target"};
  const auto kind = static_cast<std::size_t>(s.kind);
  std::ostringstream text;
  text << "t=" << Seconds(s.stamp_ns) << " kind=" << (kind < 7 ? kKinds[kind] : "?")
       << " hand=" << WireHandName(s.hand);
  return text.str();
}

// One subscribed topic, whatever its type.
class Watch {
 public:
  virtual ~Watch() = default;
  virtual std::size_t Take() = 0;  // takes what arrived, keeps the latest
  virtual std::string Last() const = 0;
  virtual std::uint64_t malformed() const = 0;
  virtual dds_entity_t handle() const = 0;

  std::string topic;
  std::uint64_t samples = 0;
  std::uint64_t interval_samples = 0;
  SteadyTime first{};
  SteadyTime last_arrival{};
};

template <typename Sample>
class TypedWatch final : public Watch {
 public:
  TypedWatch(const Participant& participant, std::string_view name) : reader_(participant, name) {
    topic = name;
  }
  std::size_t Take() override {
    received_.clear();
    const std::size_t n = reader_.Take(&received_);
    if (n > 0) last_ = received_.back();
    return n;
  }
  std::string Last() const override { return samples > 0 ? Format(last_, reader_.names()) : ""; }
  std::uint64_t malformed() const override { return reader_.malformed(); }
  dds_entity_t handle() const override { return reader_.handle(); }

 private:
  Reader<Sample> reader_;
  std::vector<Sample> received_;
  Sample last_{};
};

std::unique_ptr<Watch> MakeWatch(const Participant& participant, const std::string& topic) {
  if (topic == kJointStatesTopic) return std::make_unique<TypedWatch<JointStateSample>>(participant, topic);
  if (topic == kTargetsTopic) return std::make_unique<TypedWatch<TargetsSample>>(participant, topic);
  if (topic == kCollisionTopic) return std::make_unique<TypedWatch<CollisionStatusSample>>(participant, topic);
  if (topic == kCommandTopic) return std::make_unique<TypedWatch<CommandSample>>(participant, topic);
  return std::make_unique<TypedWatch<PointStampedSample>>(participant, topic);
}

double Rate(const Watch& watch) {
  if (watch.samples < 2) return 0.0;
  const double span = std::chrono::duration<double>(watch.last_arrival - watch.first).count();
  return span > 0.0 ? static_cast<double>(watch.samples - 1) / span : 0.0;
}

void Print(std::FILE* out, const char* prefix, const Watch& watch, double rate_hz) {
  std::fprintf(out, "%s %-28s samples=%-8llu rate=%7.1f Hz  %s\n", prefix, watch.topic.c_str(),
               static_cast<unsigned long long>(watch.samples), rate_hz, watch.Last().c_str());
}

}  // namespace

std::string MonitorTopic(const std::string& short_name) {
  for (const std::string_view topic : {kJointStatesTopic, kTargetsTopic, kCollisionTopic,
                                       kCommandTopic, kTargetRightTopic, kTargetLeftTopic}) {
    const std::string_view tail = topic.substr(topic.rfind('/') + 1);
    if (short_name == tail || short_name == topic) return std::string(topic);
  }
  throw std::runtime_error("--topics: unknown topic '" + short_name +
                           "' (joint_states, targets, collision, command, target_right, target_left)");
}

std::vector<TopicReport> RunMonitor(const MonitorOptions& options, std::FILE* out) {
  if (!(options.interval > 0.0)) {
    throw std::runtime_error("--interval: " + std::to_string(options.interval) + " must be > 0");
  }
  if (!(options.duration >= 0.0)) {
    throw std::runtime_error("--duration: " + std::to_string(options.duration) + " must be >= 0");
  }
  std::vector<std::string> topics;
  for (const auto& name : options.topics) topics.push_back(MonitorTopic(name));
  if (topics.empty()) {
    for (const char* name : {"joint_states", "targets", "collision", "command", "target_right", "target_left"}) {
      topics.push_back(MonitorTopic(name));
    }
  }

  Participant participant(options.domain_id, options.config);
  std::vector<std::unique_ptr<Watch>> watches;
  const dds_entity_t waitset = dds_create_waitset(participant.handle());
  for (const auto& topic : topics) {
    watches.push_back(MakeWatch(participant, topic));
    dds_waitset_attach(waitset, watches.back()->handle(), 0);
  }
  std::fprintf(out, "monitor: domain %u, %s, %zu topics%s\n", options.domain_id,
               Describe(options.config).c_str(), topics.size(),
               options.duration > 0.0 ? "" : ", until Ctrl-C");
  std::fflush(out);

  using namespace std::chrono;
  const SteadyTime start = steady_clock::now();
  const SteadyTime end = start + duration_cast<steady_clock::duration>(duration<double>(options.duration));
  const auto interval = duration_cast<steady_clock::duration>(duration<double>(options.interval));
  SteadyTime next_report = start + interval;
  for (;;) {
    const SteadyTime now = steady_clock::now();
    const bool finished = (options.duration > 0.0 && now >= end) || StopRequested();
    if (finished) break;
    SteadyTime wake = next_report;
    if (options.duration > 0.0) wake = std::min(wake, end);
    const auto timeout = std::clamp<std::int64_t>(duration_cast<nanoseconds>(wake - now).count(),
                                                  0, DDS_MSECS(100));
    dds_waitset_wait(waitset, nullptr, 0, timeout);
    const SteadyTime arrival = steady_clock::now();
    for (auto& watch : watches) {
      const std::size_t n = watch->Take();
      if (n == 0) continue;
      if (watch->samples == 0) watch->first = arrival;
      watch->samples += n;
      watch->interval_samples += n;
      watch->last_arrival = arrival;
    }
    if (arrival >= next_report) {
      const double span = duration<double>(interval).count();
      for (auto& watch : watches) {
        Print(out, "     ", *watch, static_cast<double>(watch->interval_samples) / span);
        watch->interval_samples = 0;
      }
      std::fflush(out);
      next_report += interval;
    }
  }

  std::vector<TopicReport> reports;
  for (const auto& watch : watches) {
    Print(out, "total", *watch, Rate(*watch));
    reports.push_back({watch->topic, watch->samples, watch->malformed(), Rate(*watch), watch->Last()});
  }
  std::fflush(out);
  dds_delete(waitset);
  return reports;
}

}  // namespace pointguard::app::dds
