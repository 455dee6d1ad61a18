#pragma once
// The 200 Hz control thread of --realtime runs: a thread that applies the real-time set-up
// to itself, runs a PeriodicLoop on the steady clock until stopped, and keeps the loop's
// statistics and what the set-up was granted for the run's summary.
//
//   SpscQueue<TargetSample> targets(64);               // perception thread -> control thread
//   PeriodicThread control({.period_ns = 5 * kNsPerMillisecond}, {.fifo = true},
//                          [&](const TickInfo& tick) {
//                            TargetSample s;
//                            while (targets.TryPop(&s)) controller.SetTarget(s);  // lock-free
//                            controller.Step();
//                            return true;
//                          });
//   ...                                                 // other threads, until StopRequested()
//   control.Join();
//   summary["loop"] = LoopStatsJson(control.stats());
//   summary["realtime"] = RealtimeJson(control.realtime());
//
// Only the control thread gets SCHED_FIFO; capture, perception and writer threads stay
// SCHED_OTHER so that they can never starve it.
#include <atomic>
#include <functional>
#include <thread>

#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/periodic_loop.h"
#include "pointguard/app/runtime/realtime.h"
#include "pointguard/app/runtime/stop_signal.h"

namespace pointguard::app {

class PeriodicThread {
 public:
  using TickFunction = std::function<bool(const TickInfo& tick)>;

  // Starts the thread at once. The loop ends when `on_tick` returns false, after
  // loop.max_ticks ticks, or when `stop` becomes true. `stop` and everything `on_tick`
  // uses must outlive Join(). Throws std::invalid_argument for a non-positive period.
  PeriodicThread(LoopOptions loop, RealtimeOptions realtime, TickFunction on_tick,
                 const std::atomic<bool>& stop = StopFlag());
  ~PeriodicThread();  // joins; the caller is expected to have requested the stop
  PeriodicThread(const PeriodicThread&) = delete;
  PeriodicThread& operator=(const PeriodicThread&) = delete;

  // Waits for the loop to end. Idempotent.
  void Join();
  // Valid after Join().
  const LoopStats& stats() const { return loop_.stats(); }
  const RealtimeReport& realtime() const { return realtime_; }

 private:
  SteadyClock clock_;
  PeriodicLoop loop_;
  RealtimeReport realtime_;
  std::thread thread_;
};

}  // namespace pointguard::app
