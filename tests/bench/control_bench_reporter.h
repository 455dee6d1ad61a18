#pragma once
// Shared main of the control benchmarks: runs with repetitions (median reported) unless the
// command line says otherwise, collects each benchmark's median CPU time per iteration, and lets
// the binary print its comparison (ratios, goals) from the same run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace pointguard::bench {

// Median CPU time per iteration of each benchmark in ns, by benchmark name. CPU time, not wall
// time: the machine is shared, and preemption inflates wall time by whole scheduler slices.
class MedianCollector : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      const bool median = run.run_type == Run::RT_Aggregate && run.aggregate_name == "median";
      const bool single = run.run_type == Run::RT_Iteration && run.repetitions <= 1;
      if (!median && !single) continue;
      const double ns = run.GetAdjustedCPUTime() * benchmark::GetTimeUnitMultiplier(benchmark::kNanosecond) /
                        benchmark::GetTimeUnitMultiplier(run.time_unit);
      medians_[run.run_name.function_name] = ns;
    }
  }
  // NaN when the benchmark did not run (filtered out).
  double MedianNs(const std::string& name) const {
    const auto it = medians_.find(name);
    return it == medians_.end() ? std::numeric_limits<double>::quiet_NaN() : it->second;
  }

 private:
  std::map<std::string, double> medians_;
};

// Runs the registered benchmarks with 10 repetitions by default, then `summary(collector)`.
inline int RunWithSummary(int argc, char** argv, const std::function<void(const MedianCollector&)>& summary) {
  std::vector<char*> args = {argv[0]};
  static char repetitions[] = "--benchmark_repetitions=10";
  static char aggregates[] = "--benchmark_report_aggregates_only=true";
  args.push_back(repetitions);
  args.push_back(aggregates);
  for (int i = 1; i < argc; ++i) args.push_back(argv[i]);  // later flags win
  int count = static_cast<int>(args.size());
  benchmark::Initialize(&count, args.data());
  if (benchmark::ReportUnrecognizedArguments(count, args.data())) return 1;
  MedianCollector collector;
  benchmark::RunSpecifiedBenchmarks(&collector);
  benchmark::Shutdown();
  std::printf("\n");
  summary(collector);
  return 0;
}

// "label: 1234.5 ns (goal <= 2000 ns: met)".
inline void PrintGoal(const char* label, double median_ns, double goal_ns) {
  std::printf("%-58s median %8.1f ns   goal <= %.0f ns: %s\n", label, median_ns, goal_ns,
              median_ns <= goal_ns ? "met" : "NOT met");
}

}  // namespace pointguard::bench
