// Runtime benchmarks: what the 200 Hz control thread can count on.
//   - Wake-up lateness of the absolute-deadline loop (clock_nanosleep TIMER_ABSTIME) at
//     200 Hz over a bounded run (10 s by default; POINTGUARD_BENCH_LOOP_SECONDS overrides),
//     under SCHED_OTHER and under SCHED_FIFO + mlockall, side by side in one run: median,
//     p99 and max lateness, and the fraction of missed deadlines.
//   - What recording costs the control thread per tick: the threaded writer's hand-off
//     (fill a preallocated row, push an index) against formatting and buffering in-thread.
// The loop benchmarks measure the machine, not the code: run them on an idle machine.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/periodic_loop.h"
#include "pointguard/app/runtime/realtime.h"

namespace {

using namespace pointguard::app;

double LoopSeconds() {
  const char* env = std::getenv("POINTGUARD_BENCH_LOOP_SECONDS");
  const double seconds = env != nullptr ? std::atof(env) : 10.0;
  return seconds > 0.0 ? seconds : 10.0;
}

// Stand-in for the controller step (the real one is benchmarked in bench_control): about
// 10 us of dependent floating-point work, so each tick does something between sleeps.
double SyntheticStep(double x) {
  for (int i = 0; i < 2000; ++i) x = std::sin(x) + 0.5;
  return x;
}

struct LoopResult {
  std::string name{};
  RealtimeReport realtime{};
  std::int64_t ticks = 0;
  double median_us = 0, p99_us = 0, max_us = 0, mean_us = 0, miss_fraction = 0;
};
std::vector<LoopResult> g_loop_results;

void BM_LoopLateness200Hz(benchmark::State& state, bool realtime) {
  const auto ticks = static_cast<std::int64_t>(std::llround(LoopSeconds() * 200.0));
  for (auto _ : state) {
    LoopResult result{.name = realtime ? "SCHED_FIFO + mlockall" : "SCHED_OTHER"};
    // A thread of its own, so that SCHED_FIFO never outlives the measurement.
    std::thread([&] {
      if (realtime) result.realtime = ApplyRealtime({.fifo = true, .fifo_priority = 80, .lock_memory = true});
      SteadyClock clock;
      PeriodicLoop loop(clock, {.period_ns = 5 * kNsPerMillisecond, .max_ticks = ticks});
      double x = 0.1;
      const LoopStats& stats = loop.Run([&](const TickInfo&) {
        x = SyntheticStep(x);
        return true;
      });
      benchmark::DoNotOptimize(x);
      result.ticks = stats.ticks;
      result.median_us = static_cast<double>(stats.lateness.median_ns()) / 1e3;
      result.p99_us = static_cast<double>(stats.lateness.p99_ns()) / 1e3;
      result.max_us = static_cast<double>(stats.lateness.max_ns()) / 1e3;
      result.mean_us = stats.lateness.mean_ns() / 1e3;
      result.miss_fraction = stats.miss_fraction();
      if (realtime) RevertRealtime(result.realtime);
    }).join();
    state.counters["ticks"] = static_cast<double>(result.ticks);
    state.counters["late_p50_us"] = result.median_us;
    state.counters["late_p99_us"] = result.p99_us;
    state.counters["late_max_us"] = result.max_us;
    state.counters["miss_pct"] = 100.0 * result.miss_fraction;
    if (realtime) state.SetLabel(result.realtime.Describe());
    g_loop_results.push_back(result);
  }
}
BENCHMARK_CAPTURE(BM_LoopLateness200Hz, sched_other, false)->Iterations(1)->Unit(benchmark::kSecond);
BENCHMARK_CAPTURE(BM_LoopLateness200Hz, sched_fifo, true)->Iterations(1)->Unit(benchmark::kSecond);

// The 8 columns of the Fig. 7 contract plus 32 more doubles: the width of a full run log.
LogSchema WideSchema() {
  std::vector<std::string> columns = {"t_ns", "tick", "d_m", "force_mps", "f_d", "zone", "closest_a", "closest_b"};
  for (int i = 0; i < 32; ++i) columns.push_back("q" + std::to_string(i));
  return LogSchema(columns);
}

void FillRow(LogRow* row, std::int64_t tick) {
  const double t = static_cast<double>(tick) * 0.005;
  row->Set(0, tick * 5 * kNsPerMillisecond);
  row->Set(1, tick);
  row->Set(2, 0.03 + 0.01 * std::sin(t));
  row->Set(3, 2.5 * std::cos(t));
  row->Set(4, 0.5 + 0.5 * std::sin(3 * t));
  row->Set(5, "yellow");
  row->Set(6, "forearm_r");
  row->Set(7, "forearm_l");
  for (std::size_t i = 0; i < 32; ++i) row->Set(8 + i, std::sin(t + static_cast<double>(i)) * 1.7);
}

void BM_RecordRow(benchmark::State& state, bool threaded) {
  const std::string path = std::string(POINTGUARD_BINARY_DIR) + (threaded ? "/bench-threaded.csv" : "/bench-sync.csv");
  std::unique_ptr<LogWriter> log;
  if (threaded) {
    log = std::make_unique<ThreadedCsvLogWriter>(path, WideSchema(), 1 << 16);
  } else {
    log = std::make_unique<CsvLogWriter>(path, WideSchema());
  }
  std::int64_t tick = 0;
  for (auto _ : state) {
    if (LogRow* row = log->BeginRow()) {
      FillRow(row, tick);
      log->CommitRow();
    }
    ++tick;
    // Rows come at 200 Hz in a run; here they come back to back, so give a threaded writer
    // a moment to drain before its (large) queue fills, outside the timed region.
    if (threaded && tick % 32'768 == 0) {
      state.PauseTiming();
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
      state.ResumeTiming();
    }
  }
  state.counters["dropped"] = static_cast<double>(log->rows_dropped());
  log->Close();
  std::remove(path.c_str());
}
BENCHMARK_CAPTURE(BM_RecordRow, sync_format_in_thread, false);
BENCHMARK_CAPTURE(BM_RecordRow, threaded_handoff, true);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!g_loop_results.empty()) {
    std::printf("\n200 Hz loop wake-up lateness over %.0f s (absolute deadlines, CLOCK_MONOTONIC):\n", LoopSeconds());
    std::printf("  %-22s %8s %10s %10s %10s %10s %8s\n", "scheduling", "ticks", "mean_us", "p50_us", "p99_us",
                "max_us", "miss_%");
    for (const LoopResult& r : g_loop_results) {
      std::printf("  %-22s %8lld %10.1f %10.1f %10.1f %10.1f %8.3f\n", r.name.c_str(),
                  static_cast<long long>(r.ticks), r.mean_us, r.median_us, r.p99_us, r.max_us,
                  100.0 * r.miss_fraction);
    }
    for (const LoopResult& r : g_loop_results) {
      if (r.realtime.fifo_requested) std::printf("  real-time set-up: %s\n", r.realtime.Describe().c_str());
    }
    if (g_loop_results.size() == 2 && g_loop_results[1].p99_us > 0.0) {
      std::printf("  p99 ratio SCHED_OTHER / SCHED_FIFO: %.2f\n", g_loop_results[0].p99_us / g_loop_results[1].p99_us);
    }
  }
  return 0;
}
