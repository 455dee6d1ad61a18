#include "pointguard/app/runtime/clock.h"

#include <cerrno>
#include <ctime>

namespace pointguard::app {

bool SimulatedClock::SleepUntilNs(std::int64_t deadline_ns) {
  if (deadline_ns > now_ns_) now_ns_ = deadline_ns;
  return true;
}

void SimulatedClock::AdvanceNs(std::int64_t dt_ns) {
  if (dt_ns > 0) now_ns_ += dt_ns;
}

std::int64_t SteadyClock::NowNs() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

bool SteadyClock::SleepUntilNs(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  // clock_nanosleep returns the error number instead of setting errno. An interrupted sleep
  // is reported to the caller, who checks its stop flag and sleeps again if it must.
  const int error = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  return error != EINTR;
}

}  // namespace pointguard::app
