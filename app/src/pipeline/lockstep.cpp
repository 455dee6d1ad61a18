#include <chrono>
#include <deque>
#include <iostream>

#include "drivers.h"
#include "pointguard/app/progress_bar.h"
#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/lockstep_scheduler.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "truth.h"

namespace pointguard::app {

LockstepResult RunLockstep(RunSetup& s, ClosedLoop& loop, Recorder& rec, DdsBridge& bridge) {
  SimulatedClock clock(s.start_ns);
  LockstepOptions lo;
  lo.control_period_ns = static_cast<std::int64_t>(std::llround(s.config.controller.dt * 1e9));
  lo.perception_period_ns = static_cast<std::int64_t>(std::llround(1e9 / s.config.perception_rate_hz));
  lo.perception_latency_ns = static_cast<std::int64_t>(std::llround(s.config.perception_latency_s * 1e9));
  lo.start_ns = s.start_ns;
  lo.duration_ns = s.duration_ns;
  if (s.reader) lo.capture_times_ns = s.reader->timestamps_ns();
  LockstepScheduler schedule(clock, lo);
  std::deque<TargetHandoff> pending;
  TickTruth tick_truth(s);
  datasets::StereoFrame frame;
  ProgressBar progress(std::string("run ") + SourceKindName(s.options.source),
                       static_cast<std::size_t>(s.duration_ns / lo.control_period_ns));
  const auto wall_start = std::chrono::steady_clock::now();
  LockstepResult result;
  for (LockstepEvent e; schedule.Next(&e);) {
    if (StopRequested()) break;
    if (s.options.max_ticks && loop.loop_metrics().ticks >= *s.options.max_ticks) break;
    switch (e.kind) {
      case LockstepEvent::Kind::kCapture: {
        FrameTruth truth;
        Eigen::Isometry3d X_WC0 = Eigen::Isometry3d::Identity();
        if (s.world) {
          frame.t_ns = e.t_ns;
          frame.index = static_cast<std::size_t>(e.index);
          const SimCapture capture = s.world->Render(1e-9 * static_cast<double>(e.t_ns - s.start_ns), loop.sim().q(),
                                                     (s.config.sim.seed << 32) + static_cast<std::uint64_t>(e.index), frame);
          X_WC0 = capture.X_WC0;
          truth = SimTruth(capture);
        } else {
          const perception::FrameStatus status = s.source->Next(frame);
          if (status == perception::FrameStatus::kEnd) break;
          if (status == perception::FrameStatus::kDropped) {
            // A warning, not the console's report: the run goes on without the frame.
            std::cerr << "pointguard run: warning: frame dropped: " << s.source->last_error() << "\n";
            rec.CountDropped();
            break;
          }
          truth = DatasetTruth(s, frame.t_ns);
        }
        const PerceptionResult& r = s.perception->Process(frame, X_WC0);
        TargetHandoff handoff = r.handoff;
        handoff.frame_index = e.index;
        pending.push_back(handoff);
        rec.RecordFrame(r, frame, truth, loop.sim().q(), loop.controller().result().gaze_capsule_on);
        bridge.PushTargets(r.targets, r.handoff.X_WF, loop.controller().kinematics().X_BW());
        break;
      }
      case LockstepEvent::Kind::kPerceptionResult: {
        while (!pending.empty() && pending.front().frame_index < e.index) pending.pop_front();
        if (pending.empty() || pending.front().frame_index != e.index) break;  // a dropped frame
        rec.RecordInput(loop.loop_metrics().ticks, e.t_ns, pending.front());
        loop.Deliver(pending.front(), e.t_ns);
        pending.pop_front();
        break;
      }
      case LockstepEvent::Kind::kControlTick: {
        if (s.has_truth) loop.SetTruth(tick_truth.At(e.t_ns));
        loop.Tick(e.index, e.t_ns, s.start_ns);
        rec.RecordTick(loop);
        PushState(bridge, loop);
        progress.Update(static_cast<std::size_t>(e.index + 1));
        break;
      }
    }
  }
  progress.Finish();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

}  // namespace pointguard::app
