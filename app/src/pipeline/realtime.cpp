#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include "drivers.h"
#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/app/runtime/spsc_queue.h"
#include "truth.h"

namespace pointguard::app {
namespace {

using control::kNumHands;

// A copy of the robot's joint values, fixed size, for the hand-off to the capture thread.
struct RobotSnapshot {
  static constexpr std::size_t kCapacity = 64;
  std::int64_t t_ns = 0;
  std::array<double, kCapacity> q{};
  std::array<bool, kNumHands> gaze_on{};
  void Set(std::int64_t t, const Eigen::VectorXd& values, const control::StepResult& r) {
    t_ns = t;
    for (Eigen::Index j = 0; j < values.size() && j < static_cast<Eigen::Index>(kCapacity); ++j) q[static_cast<std::size_t>(j)] = values[j];
    gaze_on = r.gaze_capsule_on;
  }
  Eigen::VectorXd Get(int n) const {
    Eigen::VectorXd out(n);
    for (int j = 0; j < n; ++j) out[j] = q[static_cast<std::size_t>(j)];
    return out;
  }
};

// One captured frame on its way to perception.
struct CaptureItem {
  datasets::StereoFrame frame;
  RobotSnapshot robot;
  std::optional<SimCapture> sim;
};

// The three threads of a real-time run and what they share: lock-free queues one way each
// (robot snapshots to capture, frames to perception, hand-offs to control) and done flags.
struct RealtimeRun {
  RealtimeRun(RunSetup& s_in, ClosedLoop& loop_in, Recorder& rec_in, DdsBridge& bridge_in, std::int64_t t0_in)
      : s(s_in), loop(loop_in), rec(rec_in), bridge(bridge_in), t0(t0_in), n(s_in.model.num_joints()),
        period_ns(static_cast<std::int64_t>(std::llround(s_in.config.controller.dt * 1e9))) {
    // Here, before the threads start: once the control thread runs, the controller's state is
    // its alone (capture reading result() there was a data race that TSan found).
    start_snapshot.Set(t0, s.q0, loop.controller().result());
  }

  // Capture: renders (sim) at the camera rate from the latest robot state, or reads frames.
  void Capture() {
    RobotSnapshot latest = start_snapshot;
    const auto drain = [&] {
      RobotSnapshot snap;
      while (robot_queue.TryPop(&snap)) latest = snap;
    };
    const std::int64_t frame_period = static_cast<std::int64_t>(std::llround(1e9 / s.config.perception_rate_hz));
    std::int64_t deadline = t0;
    std::optional<std::int64_t> first_frame_ns;
    for (std::int64_t index = 0; !control_done.load() && !StopRequested(); ++index) {
      CaptureItem item;
      if (s.world) {
        clock.SleepUntilNs(deadline);
        drain();
        item.frame.t_ns = clock.NowNs();
        item.frame.index = static_cast<std::size_t>(index);
        const double t_s = 1e-9 * static_cast<double>(item.frame.t_ns - t0);
        item.sim = s.world->Render(t_s, latest.Get(n), (s.config.sim.seed << 32) + static_cast<std::uint64_t>(index), item.frame);
        deadline = std::max(deadline + frame_period, clock.NowNs());
      } else {
        const perception::FrameStatus status = s.source->Next(item.frame);
        if (status == perception::FrameStatus::kEnd) break;
        if (status == perception::FrameStatus::kDropped) continue;
        // Recorded inputs (datasets, files) play at their own rate: a frame is due at its
        // timestamp. A live frame is already due: the sleep returns at once.
        if (!first_frame_ns) first_frame_ns = item.frame.t_ns;
        clock.SleepUntilNs(t0 + (item.frame.t_ns - *first_frame_ns));
        item.frame.t_ns = clock.NowNs();
        drain();
      }
      item.robot = latest;
      if (!frame_queue.TryPush(item)) frames_dropped.fetch_add(1);
    }
    source_done.store(true);
  }

  // Perception: detection, tracking, the hand-off, targets.csv, the video, DDS targets.
  void Perceive() {
    CaptureItem item;
    control::KinematicsWorkspace ws(s.model);
    for (;;) {
      if (!frame_queue.TryPop(&item)) {
        if ((source_done.load() && frame_queue.Size() == 0) || control_done.load()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      const Eigen::VectorXd q = item.robot.Get(n);
      control::ForwardKinematics(s.model, q, ws);
      const Eigen::Isometry3d X_WC0 = item.sim ? item.sim->X_WC0 : Eigen::Isometry3d::Identity();
      const PerceptionResult& r = s.perception->Process(item.frame, X_WC0);
      if (!handoff_queue.TryPush(r.handoff)) handoffs_dropped.fetch_add(1);
      const FrameTruth truth = item.sim ? SimTruth(*item.sim) : FrameTruth{};
      rec.RecordFrame(r, item.frame, truth, q, item.robot.gaze_on);
      bridge.PushTargets(r.targets, r.handoff.X_WF, ws.X_BW());
    }
  }

  // Control: 200 Hz on absolute deadlines. No allocation, locks or I/O from here on.
  void Control(RealtimeResult& result) {
    result.realtime = ApplyRealtime(RealtimeOptions{});
    PeriodicLoop periodic(clock, LoopOptions{.period_ns = period_ns, .max_ticks = -1, .first_deadline_ns = t0});
    TickTruth tick_truth(s);
    std::int64_t since_handoff = 0;
    RobotSnapshot snap;
    result.loop = periodic.Run([&](const TickInfo& tick) {
      TargetHandoff h;
      bool fresh = false;
      while (handoff_queue.TryPop(&h)) {
        rec.RecordInput(tick.tick, tick.deadline_ns, h);
        loop.Deliver(h, tick.deadline_ns);
        fresh = true;
      }
      since_handoff = fresh ? 0 : since_handoff + 1;
      result.max_handoff_gap_ticks = std::max(result.max_handoff_gap_ticks, since_handoff);
      if (s.world) loop.SetTruth(tick_truth.At(tick.deadline_ns));
      loop.Tick(tick.tick, tick.deadline_ns, t0);
      rec.RecordTick(loop);
      PushState(bridge, loop);
      snap.Set(tick.deadline_ns, loop.sim().q(), loop.controller().result());
      robot_queue.TryPush(snap);
      const bool over = s.duration_ns > 0 && tick.deadline_ns - t0 + period_ns >= s.duration_ns;
      return !over && !(source_done.load() && frame_queue.Size() == 0 && handoff_queue.Size() == 0 && !s.world);
    });
    RevertRealtime(result.realtime);
    control_done.store(true);
  }

  RunSetup& s;
  ClosedLoop& loop;
  Recorder& rec;
  DdsBridge& bridge;
  const std::int64_t t0;  // the run's start on the steady clock
  const int n;
  const std::int64_t period_ns;
  SteadyClock clock;
  RobotSnapshot start_snapshot;  // the robot as the run starts, for capture's first frames
  SpscQueue<RobotSnapshot> robot_queue{256};
  SpscQueue<CaptureItem> frame_queue{2};
  SpscQueue<TargetHandoff> handoff_queue{16};
  std::atomic<bool> source_done{false};
  std::atomic<bool> control_done{false};
  std::atomic<std::int64_t> frames_dropped{0};
  std::atomic<std::int64_t> handoffs_dropped{0};
};

}  // namespace

RealtimeResult RunRealtime(RunSetup& s, ClosedLoop& loop, Recorder& rec, DdsBridge& bridge, std::ostream& console) {
  // Real-time runs keep their own timeline: t_ns of the log is the steady clock, from 0.
  const std::int64_t t0 = SteadyClock().NowNs() + 20 * kNsPerMillisecond;
  s.start_ns = t0;
  rec.set_start_ns(t0);
  RealtimeRun run(s, loop, rec, bridge, t0);
  RealtimeResult result;
  const auto wall_start = std::chrono::steady_clock::now();
  std::thread control([&] { run.Control(result); });
  std::thread capture([&] { run.Capture(); });
  std::thread perceive([&] { run.Perceive(); });
  control.join();
  capture.join();
  perceive.join();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.frames_dropped_queue = run.frames_dropped.load();
  result.handoffs_dropped = run.handoffs_dropped.load();
  console << "realtime: " << result.realtime.Describe() << "\n";
  return result;
}

}  // namespace pointguard::app
