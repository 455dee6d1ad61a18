#pragma once
// Time sources for the runtime. Timestamps are int64 nanoseconds everywhere.
//
// SimulatedClock is the lockstep clock of dataset, sim and replay runs: time moves only when
// the program says so, so identical inputs give identical timelines (and bit-identical logs).
// SteadyClock is CLOCK_MONOTONIC: the clock of --realtime runs and live cameras. Both sleep
// to an absolute deadline, so a periodic loop written against Clock runs unchanged in both.
#include <cstdint>

namespace pointguard::app {

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000;
inline constexpr std::int64_t kNsPerMillisecond = 1'000'000;
inline constexpr std::int64_t kNsPerMicrosecond = 1'000;

class Clock {
 public:
  virtual ~Clock() = default;
  // The current time [ns]; monotonic, never decreases.
  virtual std::int64_t NowNs() const = 0;
  // Returns at or after `deadline_ns` (immediately when it has passed), or earlier when a
  // signal interrupts the sleep; returns false in that case, true when the deadline was reached.
  virtual bool SleepUntilNs(std::int64_t deadline_ns) = 0;
  // True for clocks whose time is the wall time of this machine (lateness is meaningful).
  virtual bool IsRealTime() const = 0;
};

// Deterministic lockstep time: starts at `start_ns`, moves only through SleepUntilNs (which
// jumps to the deadline) and AdvanceNs. Not thread-safe: one thread drives a lockstep run.
class SimulatedClock final : public Clock {
 public:
  explicit SimulatedClock(std::int64_t start_ns = 0) : now_ns_(start_ns) {}
  std::int64_t NowNs() const override { return now_ns_; }
  bool SleepUntilNs(std::int64_t deadline_ns) override;
  bool IsRealTime() const override { return false; }
  // Moves time forward by `dt_ns` >= 0; negative steps are ignored (time never goes back).
  void AdvanceNs(std::int64_t dt_ns);

 private:
  std::int64_t now_ns_;  // [ns]
};

// CLOCK_MONOTONIC; sleeps with clock_nanosleep(TIMER_ABSTIME) so that periodic deadlines do
// not drift with the time spent working between sleeps.
class SteadyClock final : public Clock {
 public:
  std::int64_t NowNs() const override;
  bool SleepUntilNs(std::int64_t deadline_ns) override;
  bool IsRealTime() const override { return true; }
};

}  // namespace pointguard::app
