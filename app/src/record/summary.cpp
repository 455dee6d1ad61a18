#include "pointguard/app/record/summary.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <stdexcept>

namespace pointguard::app {

void WriteJsonFile(const std::string& path, const nlohmann::json& value) {
  const std::string temporary = path + ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(temporary + ": cannot open for writing: " + std::strerror(errno));
    out << value.dump(2) << '\n';
    out.close();
    if (!out) throw std::runtime_error(temporary + ": write failed");
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string error = std::strerror(errno);
    std::remove(temporary.c_str());
    throw std::runtime_error(path + ": cannot replace with " + temporary + ": " + error);
  }
}

nlohmann::json ReadJsonFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
}

nlohmann::json DurationsJsonUs(const LatencyStats& durations) {
  const auto us = [](double ns) { return ns / 1e3; };
  return {{"count", durations.count()},
          {"mean", us(durations.mean_ns())},
          {"median", us(static_cast<double>(durations.median_ns()))},
          {"p99", us(static_cast<double>(durations.p99_ns()))},
          {"max", us(static_cast<double>(durations.max_ns()))}};
}

nlohmann::json LoopStatsJson(const LoopStats& stats) {
  return {{"ticks", stats.ticks},
          {"deadline_misses", stats.deadline_misses},
          {"miss_fraction", stats.miss_fraction()},
          {"skipped_periods", stats.skipped_periods},
          {"interrupted_sleeps", stats.interrupted_sleeps},
          {"lateness_us", DurationsJsonUs(stats.lateness)}};
}

nlohmann::json RealtimeJson(const RealtimeReport& report) {
  return {{"sched_fifo",
           {{"requested", report.fifo_requested},
            {"granted", report.fifo_granted},
            {"priority", report.fifo_priority},
            {"detail", report.fifo_detail}}},
          {"mlockall",
           {{"requested", report.mlock_requested},
            {"granted", report.mlock_granted},
            {"detail", report.mlock_detail}}}};
}

}  // namespace pointguard::app
