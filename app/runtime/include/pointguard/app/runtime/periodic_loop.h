#pragma once
// A periodic loop on absolute deadlines: the 200 Hz control thread.
//
//   SteadyClock clock;
//   PeriodicLoop loop(clock, {.period_ns = 5 * kNsPerMillisecond});
//   const LoopStats& stats = loop.Run([&](const TickInfo& tick) {
//     controller.Step(...);            // no allocation, no I/O, no locks
//     return true;                     // false ends the loop
//   });
//
// Deadlines are start + k * period, never "now + period", so time spent working does not
// accumulate as drift. Wake-up lateness (wake time - deadline) goes into a fixed histogram;
// nothing allocates per tick. A tick misses its deadline when its work ends after the next
// release; when whole periods have passed, they are skipped (counted as misses too) rather
// than run back to back, because a burst of late control commands is worse than a gap.
// With a SimulatedClock the same loop is a lockstep loop: no time passes, nothing is late.
#include <atomic>
#include <cstdint>

#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/latency_stats.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace pointguard::app {

struct LoopOptions {
  std::int64_t period_ns = 5 * kNsPerMillisecond;  // [ns] > 0
  std::int64_t max_ticks = -1;                     // ticks to run; < 0: until stopped
  // First deadline [ns]; < 0: one period after Run() starts.
  std::int64_t first_deadline_ns = -1;
};

// One tick as the tick function sees it. Invariant: deadline_ns = first_deadline_ns +
// release * period_ns, and wake_ns >= deadline_ns unless the sleep was cut short by a stop.
struct TickInfo {
  std::int64_t tick = 0;         // executed ticks before this one (0, 1, 2, ...)
  std::int64_t release = 0;      // period index; runs ahead of `tick` after skipped periods
  std::int64_t deadline_ns = 0;  // [ns] release time of this tick
  std::int64_t wake_ns = 0;      // [ns] when the loop woke up for it
};

struct LoopStats {
  std::int64_t ticks = 0;            // ticks executed
  std::int64_t deadline_misses = 0;  // overrunning ticks + skipped periods
  std::int64_t skipped_periods = 0;  // releases that were never run (after an overrun)
  std::int64_t interrupted_sleeps = 0;  // sleeps cut short by a signal
  LatencyStats lateness;             // wake_ns - deadline_ns of every executed tick [ns]
  // Misses over all releases (executed + skipped); 0 before the first tick.
  double miss_fraction() const;
};

class PeriodicLoop {
 public:
  // Throws std::invalid_argument when options.period_ns <= 0.
  PeriodicLoop(Clock& clock, LoopOptions options);

  // Runs `on_tick(const TickInfo&) -> bool` at every deadline until it returns false,
  // max_ticks ticks have run, or `stop` becomes true. Returns the statistics of this run.
  template <class TickFn>
  const LoopStats& Run(TickFn&& on_tick, const std::atomic<bool>& stop = StopFlag());

  const LoopStats& stats() const { return stats_; }
  const LoopOptions& options() const { return options_; }

 private:
  void Start();
  // Sleeps to the next deadline; false when `stop` became true meanwhile.
  bool WaitForDeadline(const std::atomic<bool>& stop);
  // Books the tick that just finished and moves to the next release.
  void FinishTick();

  Clock& clock_;
  LoopOptions options_;
  LoopStats stats_;
  TickInfo current_;
  std::int64_t first_deadline_ns_ = 0;  // [ns]
};

template <class TickFn>
const LoopStats& PeriodicLoop::Run(TickFn&& on_tick, const std::atomic<bool>& stop) {
  Start();
  while (options_.max_ticks < 0 || stats_.ticks < options_.max_ticks) {
    if (!WaitForDeadline(stop)) break;
    const bool keep_going = on_tick(static_cast<const TickInfo&>(current_));
    FinishTick();
    if (!keep_going) break;
  }
  return stats_;
}

}  // namespace pointguard::app
