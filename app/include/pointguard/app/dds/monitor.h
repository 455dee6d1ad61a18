#pragma once
// `pointguard monitor`: a real DDS subscriber to the bridge's topics that prints, per
// topic, how many samples arrived, at what rate, and the latest values.
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "pointguard/app/dds/domain.h"

namespace pointguard::app::dds {

struct MonitorOptions {
  std::uint32_t domain_id = 0;
  DomainConfig config;
  // Short names: joint_states targets collision command target_right target_left; empty: all.
  std::vector<std::string> topics;
  double duration = 0.0;  // [s]; 0 runs until SIGINT/SIGTERM
  double interval = 1.0;  // [s] between reports
};

// What one topic received. Invariant: samples == 0 implies rate_hz == 0 and last empty.
struct TopicReport {
  std::string topic;      // DDS name, e.g. rt/joint_states
  std::uint64_t samples = 0;
  std::uint64_t malformed = 0;
  double rate_hz = 0.0;   // (samples - 1) / (last arrival - first arrival)
  std::string last;       // the latest sample, one line
};

// The DDS topic of a short name ("joint_states" -> "rt/joint_states"). Throws
// std::runtime_error listing the valid names for an unknown one.
std::string MonitorTopic(const std::string& short_name);

// Subscribes, prints a report every `interval` to `out`, and a final one (lines that
// start with "total") when the duration ends or a stop is requested. Returns the final reports.
std::vector<TopicReport> RunMonitor(const MonitorOptions& options, std::FILE* out);

}  // namespace pointguard::app::dds
