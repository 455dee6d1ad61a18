#include "pointguard/app/runtime/lockstep_scheduler.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace pointguard::app {
namespace {
constexpr std::int64_t kNever = std::numeric_limits<std::int64_t>::max();

void RequireAtLeast(const char* field, std::int64_t value, std::int64_t lowest) {
  if (value < lowest) {
    throw std::invalid_argument(std::string("LockstepOptions: ") + field + ": " +
                                std::to_string(value) + " is below " + std::to_string(lowest));
  }
}
}  // namespace

LockstepScheduler::LockstepScheduler(SimulatedClock& clock, LockstepOptions options)
    : clock_(clock), options_(std::move(options)) {
  RequireAtLeast("control_period_ns", options_.control_period_ns, 1);
  RequireAtLeast("perception_period_ns", options_.perception_period_ns, 1);
  RequireAtLeast("perception_latency_ns", options_.perception_latency_ns, 0);
  RequireAtLeast("duration_ns", options_.duration_ns, 0);
  const auto& times = options_.capture_times_ns;
  const auto decrease = std::adjacent_find(times.begin(), times.end(),
                                           [](std::int64_t a, std::int64_t b) { return b < a; });
  if (decrease != times.end()) {
    throw std::invalid_argument(
        "LockstepOptions: capture_times_ns[" + std::to_string(decrease - times.begin() + 1) +
        "]: " + std::to_string(*(decrease + 1)) + " is before the previous capture " +
        std::to_string(*decrease));
  }
  if (!times.empty()) {
    first_capture_ = std::lower_bound(times.begin(), times.end(), options_.start_ns) - times.begin();
  }
  next_capture_ = next_result_ = first_capture_;
}

std::int64_t LockstepScheduler::CaptureNs(std::int64_t index) const {
  const auto& times = options_.capture_times_ns;
  if (times.empty()) return options_.start_ns + index * options_.perception_period_ns;
  return index < static_cast<std::int64_t>(times.size()) ? times[static_cast<std::size_t>(index)]
                                                          : kNever;
}

bool LockstepScheduler::Next(LockstepEvent* event) {
  const std::int64_t end = end_ns();
  const std::int64_t capture_ns = CaptureNs(next_capture_);
  const std::int64_t result_capture_ns = CaptureNs(next_result_);
  // A result never precedes its capture, so a pending result always has next_result_ < next_capture_.
  const std::int64_t result_ns = next_result_ < next_capture_
                                     ? result_capture_ns + options_.perception_latency_ns
                                     : kNever;
  const std::int64_t tick_ns = options_.start_ns + next_tick_ * options_.control_period_ns;

  // Earliest time first; ties go to the lower Kind (capture, result, tick).
  std::int64_t t_ns = tick_ns;
  LockstepEvent::Kind kind = LockstepEvent::Kind::kControlTick;
  if (result_ns <= t_ns) {
    t_ns = result_ns;
    kind = LockstepEvent::Kind::kPerceptionResult;
  }
  if (capture_ns <= t_ns) {
    t_ns = capture_ns;
    kind = LockstepEvent::Kind::kCapture;
  }
  if (t_ns >= end) return false;

  clock_.SleepUntilNs(t_ns);
  event->kind = kind;
  event->t_ns = t_ns;
  switch (kind) {
    case LockstepEvent::Kind::kCapture:
      event->index = next_capture_++;
      event->capture_ns = capture_ns;
      break;
    case LockstepEvent::Kind::kPerceptionResult:
      event->index = next_result_++;
      event->capture_ns = result_capture_ns;
      break;
    case LockstepEvent::Kind::kControlTick:
      event->index = next_tick_++;
      event->capture_ns = 0;
      break;
  }
  return true;
}

}  // namespace pointguard::app
