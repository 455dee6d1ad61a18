#pragma once
// The two ways a run is driven. Both deliver perception's hand-offs to the closed loop, tick it
// at 200 Hz and record every tick; they differ in time.
//   Lockstep (datasets and sim, the default): one thread walks the LockstepScheduler's
//     timeline on a simulated clock, so the same inputs give bit-identical logs.
//   Real time (--realtime, cameras): capture, perception and control threads joined by
//     lock-free queues; the control thread runs on absolute deadlines and never allocates.
#include <cstdint>
#include <ostream>

#include "pointguard/app/dds/run_bridge.h"
#include "pointguard/app/pipeline/closed_loop.h"
#include "pointguard/app/record/recorder.h"
#include "pointguard/app/runtime/periodic_loop.h"
#include "pointguard/app/runtime/realtime.h"
#include "run_setup.h"

namespace pointguard::app {

// The loop's state to DDS, every tick (never blocks).
inline void PushState(DdsBridge& bridge, const ClosedLoop& loop) {
  bridge.PushState(loop.sim().q(), loop.sim().qdot(), loop.controller().result(), loop.controller().kinematics().X_BW());
  bridge.PushVisualization(loop.controller(), loop.q_stepped(), loop.truth());
}

struct LockstepResult {
  double wall_s = 0;
  std::int64_t stopped_by_signal = 0;
};

LockstepResult RunLockstep(RunSetup& s, ClosedLoop& loop, Recorder& rec, DdsBridge& bridge);

struct RealtimeResult {
  double wall_s = 0;
  LoopStats loop;
  RealtimeReport realtime;
  std::int64_t frames_dropped_queue = 0;   // captures perception could not keep up with
  std::int64_t handoffs_dropped = 0;
  std::int64_t max_handoff_gap_ticks = 0;  // longest run of ticks without a fresh hand-off
};

// Sets s.start_ns to the real-time run's own start on the steady clock.
RealtimeResult RunRealtime(RunSetup& s, ClosedLoop& loop, Recorder& rec, DdsBridge& bridge, std::ostream& console);

}  // namespace pointguard::app
