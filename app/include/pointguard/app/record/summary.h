#pragma once
// summary.json helpers: atomic file writes and the runtime's blocks of the summary.
//
//   nlohmann::json summary;
//   summary["params"] = {{"d_a", 0.04}, {"d_b", 0.01}};
//   summary["loop"] = LoopStatsJson(loop.stats());        // deadline misses, lateness
//   summary["realtime"] = RealtimeJson(report);           // what SCHED_FIFO/mlockall gave
//   summary["step_time_us"] = DurationsJsonUs(step_times); // {"median", "p99", "max"}
//   WriteJsonFile(out_dir + "/summary.json", summary);
#include <cmath>
#include <string>

#include <nlohmann/json.hpp>

#include "pointguard/app/runtime/latency_stats.h"
#include "pointguard/app/runtime/periodic_loop.h"
#include "pointguard/app/runtime/realtime.h"

namespace pointguard::app {

// Writes `value` pretty-printed (2 spaces, final newline) to `path` through a temporary
// file and rename, so a reader (or a stop mid-write) never sees half a file. Throws
// std::runtime_error naming the path.
void WriteJsonFile(const std::string& path, const nlohmann::json& value);
// Throws std::runtime_error naming the path for unreadable files and JSON syntax errors.
nlohmann::json ReadJsonFile(const std::string& path);

// The number, or null when it is not finite: JSON has no infinity or NaN.
inline nlohmann::json FiniteOrNull(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

// {"count", "mean", "median", "p99", "max"} in microseconds (doubles).
nlohmann::json DurationsJsonUs(const LatencyStats& durations);
// {"ticks", "deadline_misses", "miss_fraction", "skipped_periods", "interrupted_sleeps",
//  "lateness_us": DurationsJsonUs(lateness)}.
nlohmann::json LoopStatsJson(const LoopStats& stats);
// {"sched_fifo": {"requested", "granted", "priority", "detail"}, "mlockall": {...}}.
nlohmann::json RealtimeJson(const RealtimeReport& report);

}  // namespace pointguard::app
