#include "pointguard/app/dds/control_node.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>

#include "pointguard/app/dds/controller_samples.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/control/controller.h"
#include "pointguard/robot_sim/kinematic_sim.h"
#include "pointguard/robot_sim/robot_model_file.h"

namespace pointguard::app::dds {
namespace {

constexpr double kNsPerS = 1e9;

// The latest accepted target of one hand.
struct HandInput {
  bool has_target = false;
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();
  std::int64_t stamp_ns = 0;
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

}  // namespace

ControlNodeReport RunControlNode(const ControlNodeOptions& options, std::FILE* log) {
  if (!(options.duration >= 0.0)) {
    throw std::runtime_error("--duration: " + std::to_string(options.duration) + " must be >= 0");
  }
  const std::filesystem::path model_path =
      options.model.empty() ? robot_sim::DefaultRobotModelPath() : options.model;
  const control::RobotModel model = robot_sim::LoadRobotModel(model_path);
  const control::ControllerConfig config = control::ControllerConfig::FromModel(model);
  control::Controller controller(model, config);
  robot_sim::KinematicSim sim(model, config.dt);

  Participant participant(options.domain_id, options.config);
  StatePublisherConfig publisher_config;
  publisher_config.joint_names = JointNames(model);
  publisher_config.segment_names = SegmentNames(controller.world());
  publisher_config.publish_targets = false;  // the perception node owns them
  StatePublisher publisher(participant, std::move(publisher_config));
  InputSubscriber input(participant, options.gate);
  std::fprintf(log, "control-node: %s, %d joints, domain %u, %s\n", model_path.c_str(),
               model.num_joints(), options.domain_id, Describe(options.config).c_str());
  std::fflush(log);

  ControlNodeReport report;
  report.min_distance = std::numeric_limits<double>::infinity();
  std::array<HandInput, 2> hands;
  const auto max_age_ns = static_cast<std::int64_t>(options.gate.max_age * kNsPerS);
  const Eigen::VectorXd hold = Eigen::VectorXd::Zero(model.num_joints());
  JointStateSample joint_state;
  CollisionStatusSample collision;
  TargetsSample frame;
  CommandSample command;

  auto apply = [&](const CommandSample& c) {
    HandInput& hand = hands[c.hand == Hand::kLeft ? 1 : 0];  // only read by kinds whose hand the gate checked
    switch (c.kind) {
      case CommandKind::kEnableOcclusionAvoidance: controller.SetGazeCapsulesEnabled(true); break;
      case CommandKind::kDisableOcclusionAvoidance: controller.SetGazeCapsulesEnabled(false); break;
      case CommandKind::kAttachObject:
        controller.AttachObject(ToControlHand(c.hand),
                                HeldCapsule(model, config, c.hand, c.object_radius, c.object_length));
        break;
      case CommandKind::kDetachObject: controller.DetachObject(); break;
      case CommandKind::kSetAvoidanceMode:
        controller.SetMode(c.avoidance_mode == AvoidanceMode::kAllYellowPairs
                               ? control::AvoidanceMode::kMultiPair
                               : control::AvoidanceMode::kPaper);
        break;
      case CommandKind::kSetManualTarget:
        hand.has_manual = true;
        hand.p_BT_manual = c.p_BT;
        break;
      case CommandKind::kClearManualTarget: hand.has_manual = false; break;
    }
    ++report.commands_applied;
  };

  using SteadyClock = std::chrono::steady_clock;
  const auto period = std::chrono::nanoseconds(static_cast<std::int64_t>(config.dt * kNsPerS));
  const auto start = SteadyClock::now();
  const auto end = start + std::chrono::duration_cast<SteadyClock::duration>(
                               std::chrono::duration<double>(options.duration));
  auto deadline = start;
  while (!StopRequested() && (options.duration <= 0.0 || deadline < end)) {
    std::this_thread::sleep_until(deadline);
    if (SteadyClock::now() - deadline > period) ++report.missed_deadlines;
    const std::int64_t now_ns = WallClockNs();

    while (input.TryPopTargets(&frame)) {
      for (std::uint32_t i = 0; i < frame.count; ++i) {
        const TargetSample& target = frame.targets[i];
        HandInput& hand = hands[static_cast<std::size_t>(target.hand)];
        if (target.stamp_ns < hand.stamp_ns) continue;  // older than what we have
        hand.has_target = true;
        hand.p_BT = target.p_BT;
        hand.stamp_ns = target.stamp_ns;
      }
    }
    while (input.TryPopCommand(&command)) apply(command);

    // Targets come in B; the controller wants W (B as of the last step; the heel stays at rest).
    const Eigen::Isometry3d X_WB = controller.kinematics().X_BW().inverse();
    for (std::size_t h = 0; h < hands.size(); ++h) {
      HandInput& hand = hands[h];
      const bool fresh = hand.has_target && now_ns - hand.stamp_ns <= max_age_ns;
      if (hand.has_target && !fresh && !hand.lost) {
        hand.lost = true;
        ++report.lost_events;
        std::fprintf(log, "control-node: %s target lost (no fresh target for %.2f s): holding\n",
                     h == 0 ? "right" : "left", options.gate.max_age);
        std::fflush(log);
      } else if (fresh && hand.lost) {
        hand.lost = false;
        ++report.resumed_events;
        std::fprintf(log, "control-node: %s target back: resuming\n", h == 0 ? "right" : "left");
        std::fflush(log);
      }
      // Lost: the goal stays (hold_last). Manual targets win over perception.
      const bool has_goal = hand.has_manual || fresh;
      if (!has_goal) continue;
      const Eigen::Vector3d p_WT = X_WB * (hand.has_manual ? hand.p_BT_manual : hand.p_BT);
      if (!hand.has_goal || p_WT != hand.goal) {
        controller.SetTarget(h == 0 ? control::Hand::kRight : control::Hand::kLeft, p_WT);
        hand.has_goal = true;
        hand.goal = p_WT;
      }
    }

    // The step runs every tick (its collision status is published); its motion applies
    // only once a hand has had a goal: until then the robot holds its initial posture.
    const control::StepResult& result = controller.Step(sim.q());
    if (result.status != control::StepStatus::kOk) ++report.invalid_steps;
    const bool any_goal = hands[0].has_goal || hands[1].has_goal;
    sim.Integrate(any_goal ? result.qdot : hold);
    if (result.num_evaluated > 0) report.min_distance = std::min(report.min_distance, result.d);

    const std::int64_t stamp_ns = WallClockNs();
    FillJointState(sim.q(), sim.qdot(), stamp_ns, &joint_state);
    publisher.PushJointState(joint_state);
    FillCollisionStatus(result, controller.kinematics().X_BW(), stamp_ns, &collision);
    publisher.PushCollisionStatus(collision);
    ++report.ticks;
    deadline += period;
  }
  publisher.Flush(1'000'000'000);
  report.input = input.stats();
  report.published = publisher.stats();
  return report;
}

void PrintControlNodeReport(const ControlNodeReport& report, std::FILE* out) {
  std::fprintf(out, "control-node: ticks=%lld missed_deadlines=%lld invalid_steps=%lld min_distance=%.4f m\n",
               static_cast<long long>(report.ticks), static_cast<long long>(report.missed_deadlines),
               static_cast<long long>(report.invalid_steps), report.min_distance);
  std::fprintf(out, "control-node: lost_events=%lld resumed_events=%lld commands_applied=%lld\n",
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
  std::fflush(out);
}

}  // namespace pointguard::app::dds
