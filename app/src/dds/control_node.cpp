#include "pointguard/app/dds/control_node.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <thread>

#include "pointguard/app/dds/controller_samples.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/app/dds/writer_watch.h"
#include "pointguard/app/pipeline/lost_target.h"
#include "pointguard/app/pipeline/pointing.h"
#include "pointguard/app/runtime/periodic_thread.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/app/runtime/spsc_queue.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/control_loop.h"
#include "pointguard/robot_sim/head_rig.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/target_motion.h"
#include "pointguard/app/hands.h"

namespace pointguard::app::dds {
namespace {

constexpr double kNsPerS = 1e9;

// The latest accepted target of one hand.
struct HandInput {
  bool has_target = false;
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();  // the tracker's estimate at valid_ns
  Eigen::Vector3d v_BT = Eigen::Vector3d::Zero();
  std::int64_t valid_ns = 0;
  std::int64_t stamp_ns = 0;  // last observation
  bool lost = false;  // had a target, and it went stale
  bool has_manual = false;
  Eigen::Vector3d p_BT_manual = Eigen::Vector3d::Zero();
  bool has_goal = false;
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  // what the controller was last given
};

// The body-schema capsule of a Command, in the hand link's frame: it starts at the hand
// tip and extends `length` further out along the direction from the link origin to the tip.
control::Capsule HeldCapsule(const control::RobotModel& model, const control::ControllerConfig& config,
                             Hand hand, double radius, double length) {
  const auto& tip = model.points()[static_cast<std::size_t>(
      model.PointIndex(hand == Hand::kLeft ? config.left_tip : config.right_tip))];
  const Eigen::Vector3d direction =
      tip.p_LP.norm() > 1e-9 ? Eigen::Vector3d(tip.p_LP.normalized()) : Eigen::Vector3d::UnitX();
  return {tip.p_LP, tip.p_LP + length * direction, radius};
}

// The controller's mode a Command names (the gate has let only known ones through).
control::AvoidanceMode ControllerMode(AvoidanceMode mode) {
  switch (mode) {
    case AvoidanceMode::kClosestPair: return control::AvoidanceMode::kPaper;
    case AvoidanceMode::kAllYellowPairs: return control::AvoidanceMode::kMultiPair;
    case AvoidanceMode::kTaskQp: return control::AvoidanceMode::kQp;
  }
  return control::AvoidanceMode::kPaper;
}

// What the control thread tells the main thread (which logs it).
struct NodeEvent {
  enum class Kind : std::uint8_t { kStarted, kLost, kResumed };
  Kind kind = Kind::kStarted;
  std::size_t hand = 0;  // kLost, kResumed: 0 right, 1 left
};

// The control thread's inputs: the latest target of each hand and the Commands from DDS,
// turned into the controller's goals. Allocation-free and non-blocking; lost and resumed
// events go to the main thread through `events`.
class NodeInputs {
 public:
  NodeInputs(const control::RobotModel& model, const control::ControllerConfig& config,
             const LostTargetResponse& lost_response, std::int64_t max_age_ns, ControlNodeReport& report,
             SpscQueue<NodeEvent>& events)
      : model_(model), config_(config), lost_response_(lost_response), max_age_ns_(max_age_ns), report_(report),
        events_(events) {}

  // Takes every target and Command the subscriber has accepted since the last tick.
  // `visualization` (may be null) draws the targets as they arrive.
  void Drain(InputSubscriber& input, control::Controller& controller, VisualizationPublisher* visualization) {
    while (input.TryPopTargets(&frame_)) {
      if (visualization) visualization->PushTargets(frame_);
      for (std::uint32_t i = 0; i < frame_.count; ++i) {
        const TargetSample& target = frame_.targets[i];
        HandInput& hand = hands_[static_cast<std::size_t>(target.hand)];  // the gate checked it
        if (target.stamp_ns < hand.stamp_ns) continue;  // older than what we have
        hand.has_target = true;
        hand.p_BT = target.p_BT;
        hand.v_BT = target.v_BT;
        hand.stamp_ns = target.stamp_ns;
        hand.valid_ns = target.stamp_ns + std::llround(target.stale_age * kNsPerS);
      }
    }
    while (input.TryPopCommand(&command_)) Apply(command_, controller);
  }

  // Each hand's goal at now_ns: its manual target, its fresh target predicted to now, or what
  // the lost-target policy gives it once the target is stale.
  void UpdateGoals(std::int64_t now_ns, control::Controller& controller) {
    // Targets come in B; the controller wants W (B as of the last step; the heel stays at rest).
    const Eigen::Isometry3d X_WB = controller.kinematics().X_BW().inverse();
    for (std::size_t h = 0; h < hands_.size(); ++h) {
      HandInput& hand = hands_[h];
      const bool fresh = hand.has_target && now_ns - hand.stamp_ns <= max_age_ns_;
      if (hand.has_target && !fresh && !hand.lost) {
        hand.lost = true;
        ++report_.lost_events;
        events_.TryPush({NodeEvent::Kind::kLost, h});
        if (!hand.has_manual) {
          if (const Eigen::Vector3d* goal = lost_response_.GoalWhenLost(control::kHands[h])) SetGoal(h, *goal, controller);
        }
      } else if (fresh && hand.lost) {
        hand.lost = false;
        ++report_.resumed_events;
        events_.TryPush({NodeEvent::Kind::kResumed, h});
      }
      // Manual targets win over perception; a lost hand keeps what the policy gave it.
      if (hand.has_manual) {
        SetGoal(h, X_WB * hand.p_BT_manual, controller);
      } else if (fresh) {
        // The target predicted to now, as the in-process loop does at every tick: a goal that
        // steps at the perception rate moves the gaze capsules in steps, and a hand resting
        // against one ripples at that rate.
        const double ahead_s = static_cast<double>(std::max<std::int64_t>(0, now_ns - hand.valid_ns)) / kNsPerS;
        SetGoal(h, X_WB * Eigen::Vector3d(hand.p_BT + ahead_s * hand.v_BT), controller);
      }
    }
  }

  bool any_goal() const { return hands_[0].has_goal || hands_[1].has_goal; }

 private:
  void Apply(const CommandSample& c, control::Controller& controller) {
    HandInput& hand = hands_[HandIndex(c.hand)];  // only read by kinds whose hand the gate checked
    switch (c.kind) {
      case CommandKind::kEnableOcclusionAvoidance: controller.SetGazeCapsulesEnabled(true); break;
      case CommandKind::kDisableOcclusionAvoidance: controller.SetGazeCapsulesEnabled(false); break;
      case CommandKind::kAttachObject:
        controller.AttachObject(c.hand, HeldCapsule(model_, config_, c.hand, c.object_radius, c.object_length));
        break;
      case CommandKind::kDetachObject: controller.DetachObject(); break;
      case CommandKind::kSetAvoidanceMode:
        controller.SetMode(ControllerMode(c.avoidance_mode));
        break;
      case CommandKind::kSetManualTarget:
        hand.has_manual = true;
        hand.p_BT_manual = c.p_BT;
        break;
      case CommandKind::kClearManualTarget: hand.has_manual = false; break;
    }
    ++report_.commands_applied;
  }

  void SetGoal(std::size_t h, const Eigen::Vector3d& p_WT, control::Controller& controller) {
    HandInput& hand = hands_[h];
    if (hand.has_goal && p_WT == hand.goal) return;
    controller.SetTarget(control::kHands[h], p_WT);
    hand.has_goal = true;
    hand.goal = p_WT;
  }

  const control::RobotModel& model_;
  const control::ControllerConfig& config_;
  const LostTargetResponse& lost_response_;
  std::int64_t max_age_ns_;
  ControlNodeReport& report_;
  SpscQueue<NodeEvent>& events_;
  std::array<HandInput, control::kNumHands> hands_;
  TargetsSample frame_;
  CommandSample command_;
};

// The generator's posture (robot_sim::kGeneratePosture over the rest configuration).
Eigen::VectorXd InitialPosture(const control::RobotModel& model) {
  return robot_sim::GeneratePosture(model);
}

}  // namespace

ControlNodeReport RunControlNode(const ControlNodeOptions& options, std::FILE* log) {
  if (!(options.duration >= 0.0)) {
    throw std::runtime_error("--duration: " + std::to_string(options.duration) + " must be >= 0");
  }
  const std::filesystem::path model_path =
      options.model.empty() ? robot_sim::DefaultRobotModelPath() : options.model;
  const control::RobotModel model = robot_sim::LoadRobotModel(model_path);
  control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  if (options.head_cameras && !options.calibration.empty()) {
    throw std::runtime_error("--head-cameras and --calibration " + options.calibration.string() +
                             ": the targets are seen by the head or by a fixed rig, not both");
  }
  std::optional<FixedRig> fixed_rig;
  if (!options.calibration.empty()) {
    fixed_rig = ReadFixedRig(options.calibration);
    ApplyPointingDefaults(fixed_rig->targets, fixed_rig->rig, false, config);
  }
  if (options.head_cameras) {
    // The cards perception-node --sim renders, seen by the head rig at the initial posture.
    const datasets::TargetsDescription cards = DefaultTargetCards();
    control::KinematicsWorkspace ws(model);
    control::ForwardKinematics(model, InitialPosture(model), ws);
    ApplyPointingDefaults(cards, robot_sim::HumanoidHeadRig(640, 480, 10.0, model, ws), true, config);
  }
  // The robot's own pairs are measured apart from the virtual segments' (min_distance).
  robot_sim::ControlLoop loop(model, config, InitialPosture(model), {.walk = std::nullopt, .measures = {.self_distance = true}});
  control::Controller& controller = loop.controller();
  controller.SetGazeCapsulesEnabled(options.occlusion_avoidance);
  if (fixed_rig) controller.SetGazeCapsuleOriginInB(fixed_rig->rig.CentreInB());
  const LostTargetResponse lost_response(model, config, options.lost_policy);

  Participant participant(options.domain_id, options.config);
  StatePublisherConfig publisher_config;
  publisher_config.joint_names = JointNames(model);
  publisher_config.segment_names = SegmentNames(controller.world());
  publisher_config.publish_targets = false;  // the perception node owns them
  StatePublisher publisher(participant, std::move(publisher_config));
  const std::unique_ptr<VisualizationPublisher> visualization =
      options.visualization ? MakeVisualizationPublisher(participant, controller,
                                                         fixed_rig ? view::FixedCameraMount(model, fixed_rig->rig)
                                                                   : view::HeadCameraMount(model))
                            : nullptr;
  VisualizationSample visual;
  InputSubscriber input(participant, options.gate);
  std::fprintf(log, "control-node: %s, %d joints, domain %u, %s, lost targets: %s, occlusion avoidance %s\n",
               model_path.c_str(), model.num_joints(), options.domain_id, Describe(options.config).c_str(),
               std::string(LostTargetPolicyName(options.lost_policy)).c_str(),
               options.occlusion_avoidance ? "on" : "off");
  if (fixed_rig) {
    const Eigen::Vector3d p_B = fixed_rig->rig.CentreInB();
    std::fprintf(log, "control-node: fixed rig %s: gaze capsules start at its cameras' midpoint (%.3f, %.3f, %.3f) m in B\n",
                 options.calibration.c_str(), p_B.x(), p_B.y(), p_B.z());
  }
  std::fflush(log);

  ControlNodeReport report;
  report.lost_policy = options.lost_policy;
  JointStateSample joint_state;
  CollisionStatusSample collision;
  // The control thread: everything in it is allocation-free and non-blocking; its events
  // reach the log through `events`.
  SpscQueue<NodeEvent> events(64);
  NodeInputs inputs(model, config, lost_response, static_cast<std::int64_t>(options.gate.max_age * kNsPerS), report, events);
  std::atomic<bool> done{false};
  const std::int64_t max_ticks =
      options.duration > 0.0 ? std::max<std::int64_t>(1, std::llround(options.duration / config.dt)) : -1;
  LoopOptions loop_options;
  loop_options.period_ns = std::llround(config.dt * kNsPerS);
  PeriodicThread control_thread(loop_options, options.realtime, [&](const TickInfo& tick) {
    if (tick.tick == 0) events.TryPush({NodeEvent::Kind::kStarted, 0});
    const std::int64_t now_ns = WallClockNs();
    inputs.Drain(input, controller, visualization.get());
    inputs.UpdateGoals(now_ns, controller);
    // The step runs every tick (its collision status is published); its motion applies
    // only once a hand has had a goal: until then the robot holds its initial posture.
    loop.Tick(0.0, inputs.any_goal());

    const std::int64_t stamp_ns = WallClockNs();
    FillJointState(loop.sim().q(), loop.sim().qdot(), stamp_ns, &joint_state);
    publisher.PushJointState(joint_state);
    FillCollisionStatus(loop.result(), controller.kinematics().X_BW(), stamp_ns, &collision);
    publisher.PushCollisionStatus(collision);
    if (visualization) {  // the stepped q, as the world's primitives
      FillVisualization(controller, controller.kinematics().q(), stamp_ns, {}, &visual);
      visualization->PushState(visual);
    }
    const bool keep_going = max_ticks < 0 || loop.metrics().ticks < max_ticks;
    if (!keep_going) done.store(true, std::memory_order_release);
    return keep_going;
  });

  // The main thread logs what the control thread reports, until the run ends.
  auto drain = [&] {
    NodeEvent event;
    while (events.TryPop(&event)) {
      const char* hand = event.hand == 0 ? "right" : "left";
      switch (event.kind) {
        case NodeEvent::Kind::kStarted:  // the pop orders this read after the thread's set-up
          std::fprintf(log, "control-node: control thread at %.0f Hz, %s\n", 1.0 / config.dt,
                       control_thread.realtime().Describe().c_str());
          break;
        case NodeEvent::Kind::kLost:
          std::fprintf(log, "control-node: %s target lost (no fresh target for %.2f s): %s\n", hand,
                       options.gate.max_age,
                       options.lost_policy == LostTargetPolicy::kHoldLast ? "holding its last goal" : "returning to rest");
          break;
        case NodeEvent::Kind::kResumed: std::fprintf(log, "control-node: %s target back: resuming\n", hand); break;
      }
      std::fflush(log);
    }
  };
  // Another writer of rt/joint_states (a second control-node, a `run` with DDS) interleaves two
  // robots on the topic: said once, when discovery first shows it.
  WriterWatch joint_state_writers(participant, std::string(kJointStatesTopic));
  bool warned_other_writer = false;
  for (int wake = 0; !done.load(std::memory_order_acquire) && !StopRequested(); ++wake) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    drain();
    if (!warned_other_writer && wake % 10 == 0 && joint_state_writers.OtherWriters() > 0) {
      warned_other_writer = true;
      std::fprintf(log, "control-node: warning: another participant writes %s on domain %u (a second control-node "
                        "or a run?); subscribers will see two robots interleaved\n",
                   joint_state_writers.topic().c_str(), options.domain_id);
      std::fflush(log);
    }
  }
  control_thread.Join();
  drain();
  publisher.Flush(1'000'000'000);
  const robot_sim::LoopMetrics& m = loop.metrics();
  report.ticks = m.ticks;
  report.invalid_steps = m.invalid_steps;
  report.min_distance = m.min_self_distance_m;
  report.min_clearance = m.min_distance_m;
  report.loop = control_thread.stats();
  report.realtime = control_thread.realtime();
  report.input = input.stats();
  report.published = publisher.stats();
  if (visualization) report.visualization = visualization->stats();
  return report;
}

void PrintControlNodeReport(const ControlNodeReport& report, std::FILE* out) {
  std::fprintf(out,
               "control-node: ticks=%lld deadline_misses=%lld invalid_steps=%lld min_distance=%.4f m "
               "min_clearance=%.4f m\n",
               static_cast<long long>(report.ticks), static_cast<long long>(report.loop.deadline_misses),
               static_cast<long long>(report.invalid_steps), report.min_distance, report.min_clearance);
  const LatencyStats& late = report.loop.lateness;
  std::fprintf(out,
               "control-node: loop skipped_periods=%lld lateness_median=%.1f us lateness_p99=%.1f us "
               "lateness_max=%.1f us\n",
               static_cast<long long>(report.loop.skipped_periods), 1e-3 * static_cast<double>(late.median_ns()),
               1e-3 * static_cast<double>(late.p99_ns()), 1e-3 * static_cast<double>(late.max_ns()));
  std::fprintf(out, "control-node: realtime %s\n", report.realtime.Describe().c_str());
  std::fprintf(out, "control-node: lost_policy=%s lost_events=%lld resumed_events=%lld commands_applied=%lld\n",
               std::string(LostTargetPolicyName(report.lost_policy)).c_str(),
               static_cast<long long>(report.lost_events), static_cast<long long>(report.resumed_events),
               static_cast<long long>(report.commands_applied));
  auto counters = [&](const char* what, const GateCounters& c) {
    std::fprintf(out, "control-node: %s accepted=%llu rejected=%llu", what,
                 static_cast<unsigned long long>(c.accepted()), static_cast<unsigned long long>(c.rejected()));
    for (std::size_t v = 1; v < kVerdictCount; ++v) {
      std::fprintf(out, " %s=%llu", std::string(ToString(static_cast<Verdict>(v))).c_str(),
                   static_cast<unsigned long long>(c.by_verdict[v]));
    }
    std::fprintf(out, "\n");
  };
  counters("targets", report.input.targets);
  counters("commands", report.input.commands);
  std::fprintf(out, "control-node: malformed=%llu published joint_states=%llu collision=%llu dropped=%llu\n",
               static_cast<unsigned long long>(report.input.malformed),
               static_cast<unsigned long long>(report.published.joint_states_written),
               static_cast<unsigned long long>(report.published.collision_written),
               static_cast<unsigned long long>(report.published.dropped));
  std::fprintf(out, "control-node: visualization robot_description+tf_static=%llu tf=%llu markers=%llu write_errors=%llu\n",
               static_cast<unsigned long long>(report.visualization.static_written),
               static_cast<unsigned long long>(report.visualization.tf_written),
               static_cast<unsigned long long>(report.visualization.markers_written),
               static_cast<unsigned long long>(report.visualization.write_errors));
  std::fflush(out);
}

}  // namespace pointguard::app::dds
