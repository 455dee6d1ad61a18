#pragma once
// The multi-rate lockstep timeline of dataset, sim and replay runs.
//
// Three event streams on one simulated clock: camera captures (every perception period, or
// at a dataset's own timestamps), perception results (each capture's result becomes
// available a modelled latency later, as it would on the real machine), and control ticks
// (every control period). Everything is integer nanoseconds and the order of simultaneous
// events is fixed (capture, then result, then tick: a tick sees a result due at its own
// time), so identical inputs give identical event sequences and bit-identical logs.
//
//   SimulatedClock clock;
//   LockstepScheduler schedule(clock, {.duration_ns = 10 * kNsPerSecond});
//   for (LockstepEvent e; schedule.Next(&e);) {
//     switch (e.kind) {
//       case LockstepEvent::Kind::kCapture: perception.Process(frames[e.index]); break;
//       case LockstepEvent::Kind::kPerceptionResult: controller.SetTargets(results[e.index]); break;
//       case LockstepEvent::Kind::kControlTick: controller.Step(); break;
//     }
//   }
#include <cstdint>
#include <vector>

#include "pointguard/app/runtime/clock.h"

namespace pointguard::app {

struct LockstepOptions {
  std::int64_t control_period_ns = 5 * kNsPerMillisecond;       // [ns] > 0; 200 Hz
  std::int64_t perception_period_ns = 100 * kNsPerMillisecond;  // [ns] > 0; 10 Hz
  std::int64_t perception_latency_ns = 0;  // [ns] >= 0, capture to result
  std::int64_t start_ns = 0;               // [ns] time of the first tick and capture
  std::int64_t duration_ns = 0;            // [ns] events at t < start + duration happen
  // Capture times [ns], increasing; when given they replace perception_period_ns (a
  // dataset's timestamps). Captures before start_ns are not delivered.
  std::vector<std::int64_t> capture_times_ns{};
};

// Invariant: events come in non-decreasing t_ns; for equal t_ns in the order of Kind.
struct LockstepEvent {
  enum class Kind { kCapture = 0, kPerceptionResult = 1, kControlTick = 2 };
  Kind kind = Kind::kControlTick;
  std::int64_t t_ns = 0;        // [ns] when the event happens (the clock reads this)
  std::int64_t index = 0;       // tick index, or frame index (capture and its result)
  std::int64_t capture_ns = 0;  // [ns] capture time of the frame (captures and results)
};

class LockstepScheduler {
 public:
  // Throws std::invalid_argument naming the field for periods <= 0, negative latency or
  // duration, or capture times that decrease.
  LockstepScheduler(SimulatedClock& clock, LockstepOptions options);

  // The next event, with the clock moved to its time; false when the run is over.
  bool Next(LockstepEvent* event);

  const LockstepOptions& options() const { return options_; }
  std::int64_t end_ns() const { return options_.start_ns + options_.duration_ns; }

 private:
  // Capture time of frame `index` [ns]; INT64_MAX past the last frame.
  std::int64_t CaptureNs(std::int64_t index) const;

  SimulatedClock& clock_;
  LockstepOptions options_;
  std::int64_t first_capture_ = 0;  // first frame index at or after start_ns
  std::int64_t next_tick_ = 0;
  std::int64_t next_capture_ = 0;
  std::int64_t next_result_ = 0;
};

}  // namespace pointguard::app
