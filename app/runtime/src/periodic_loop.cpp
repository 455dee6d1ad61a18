#include "pointguard/app/runtime/periodic_loop.h"

#include <stdexcept>
#include <string>

namespace pointguard::app {

double LoopStats::miss_fraction() const {
  const std::int64_t releases = ticks + skipped_periods;
  return releases == 0 ? 0.0
                       : static_cast<double>(deadline_misses) / static_cast<double>(releases);
}

PeriodicLoop::PeriodicLoop(Clock& clock, LoopOptions options) : clock_(clock), options_(options) {
  if (options_.period_ns <= 0) {
    throw std::invalid_argument("PeriodicLoop: period_ns: " + std::to_string(options_.period_ns) +
                                " is not positive");
  }
}

void PeriodicLoop::Start() {
  stats_.ticks = stats_.deadline_misses = stats_.skipped_periods = stats_.interrupted_sleeps = 0;
  stats_.lateness.Reset();
  first_deadline_ns_ = options_.first_deadline_ns >= 0 ? options_.first_deadline_ns
                                                       : clock_.NowNs() + options_.period_ns;
  current_ = TickInfo{0, 0, first_deadline_ns_, 0};
}

bool PeriodicLoop::WaitForDeadline(const std::atomic<bool>& stop) {
  while (!stop.load(std::memory_order_relaxed)) {
    if (clock_.SleepUntilNs(current_.deadline_ns)) {
      current_.wake_ns = clock_.NowNs();
      // A stop that arrived during the sleep wins over the tick.
      return !stop.load(std::memory_order_relaxed);
    }
    ++stats_.interrupted_sleeps;
  }
  return false;
}

void PeriodicLoop::FinishTick() {
  const std::int64_t period_ns = options_.period_ns;
  stats_.lateness.Add(current_.wake_ns - current_.deadline_ns);
  ++stats_.ticks;

  std::int64_t next_release = current_.release + 1;
  const std::int64_t end_ns = clock_.NowNs();
  const std::int64_t next_deadline_ns = first_deadline_ns_ + next_release * period_ns;
  if (end_ns > next_deadline_ns) {
    ++stats_.deadline_misses;  // this tick overran into the next period
    // Releases whose whole period has already passed are skipped, not run in a burst.
    const std::int64_t skipped = (end_ns - next_deadline_ns) / period_ns;
    stats_.skipped_periods += skipped;
    stats_.deadline_misses += skipped;
    next_release += skipped;
  }
  current_.tick = stats_.ticks;
  current_.release = next_release;
  current_.deadline_ns = first_deadline_ns_ + next_release * period_ns;
}

}  // namespace pointguard::app
