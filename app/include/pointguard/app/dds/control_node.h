#pragma once
// `pointguard control-node`: the control half of the two-process deployment.
//
// Runs the 200 Hz collision-avoiding controller on the simulated robot (KinematicSim) in a
// PeriodicThread: absolute deadlines on CLOCK_MONOTONIC (clock_nanosleep TIMER_ABSTIME),
// SCHED_FIFO and mlockall when the process may have them (the report says what was granted
// and why not), deadline misses and wake-up lateness counted. Targets and Commands arrive
// over DDS through the input gate (InputSubscriber); the state leaves through the
// StatePublisher: rt/joint_states (every joint of the model) and rt/pointguard/collision,
// every tick. The control thread never blocks, allocates or does I/O: its events (lost,
// resumed) go through a lock-free queue to the main thread, which logs them.
//
// The robot starts in the generator's posture (robot_sim::kGeneratePosture: the rest
// configuration with the head tilted down at the workspace, so simulated head cameras see
// the targets) and holds it until a target arrives. A hand whose target has not been
// refreshed for the gate's max_age (perception died, the tag left the view) is lost and
// follows the lost-target policy (LostTargetResponse: hold_last by default, or
// return_to_rest); it resumes as soon as fresh targets arrive. A manual target (Command
// SET_MANUAL_TARGET) overrides perception for its hand until CLEAR_MANUAL_TARGET. The heel
// stays at rest, so B coincides with W.
#include <cstdint>
#include <cstdio>
#include <filesystem>

#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/input_subscriber.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/dds/visualization_publisher.h"
#include "pointguard/app/dds/target_gate.h"
#include "pointguard/app/runtime/periodic_loop.h"
#include "pointguard/app/runtime/realtime.h"
#include "pointguard/app/pipeline/lost_target.h"

namespace pointguard::app::dds {

struct ControlNodeOptions {
  std::uint32_t domain_id = 0;
  DomainConfig config;
  std::filesystem::path model;  // robot model YAML; empty: robot_sim/models/humanoid.yaml
  double duration = 0.0;        // [s]; 0 runs until SIGINT/SIGTERM
  TargetGateConfig gate;
  LostTargetPolicy lost_policy = LostTargetPolicy::kHoldLast;
  // The gaze-line capsules that keep the arms out of the cameras' view of the targets (the
  // controller's default: off); Commands switch them at run time.
  bool occlusion_avoidance = false;
  // The targets are tag cards seen by the robot's own head cameras (perception-node --sim):
  // the controller takes `run`'s pointing defaults for them (ApplyPointingDefaults: gaze
  // capsule sized from the tag and the baseline, upright torso so the cards stay in view).
  bool head_cameras = false;
  // The targets are seen by a stereo rig fixed in B (perception-node --dataset or --camera):
  // its calibration directory (cam0/ and cam1/ sensor.yaml, optional targets0/). The gaze
  // capsules then start at the rig's camera midpoint, not at the head, and the pointing
  // defaults are `run --dataset`'s. Empty: no rig (the head's camera point, when capsules are on).
  std::filesystem::path calibration;
  RealtimeOptions realtime;     // SCHED_FIFO and mlockall of the control thread, when permitted
  bool visualization = true;    // rt/robot_description, rt/tf, rt/tf_static, rt/pointguard/markers
};

// What a run did. Invariants: ticks == loop.ticks; ticks == published.joint_states_written +
// dropped joint states (+ write errors) once the publisher has flushed.
struct ControlNodeReport {
  std::int64_t ticks = 0;
  std::int64_t lost_events = 0;       // a hand's target went stale
  std::int64_t resumed_events = 0;    // a lost hand got a fresh target again
  std::int64_t commands_applied = 0;
  std::int64_t invalid_steps = 0;     // Step() statuses other than ok
  double min_distance = 0.0;          // [m] smallest distance between the robot's own segments
  double min_clearance = 0.0;         // [m] smallest closest-pair distance the controller saw,
                                      // virtual segments (gaze capsules, held object) included
  LostTargetPolicy lost_policy = LostTargetPolicy::kHoldLast;
  LoopStats loop;                     // deadline misses, wake-up lateness
  RealtimeReport realtime;            // what SCHED_FIFO / mlockall were granted
  InputSubscriberStats input;
  StatePublisherStats published;
  VisualizationStats visualization;
};

// Runs until the duration ends or a stop is requested; logs events to `log`.
ControlNodeReport RunControlNode(const ControlNodeOptions& options, std::FILE* log);

// The report as the lines `pointguard control-node` prints at its end.
void PrintControlNodeReport(const ControlNodeReport& report, std::FILE* out);

}  // namespace pointguard::app::dds
