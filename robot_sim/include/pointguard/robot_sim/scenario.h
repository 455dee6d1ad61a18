#pragma once
// The paper's experiments (Sec. IV-B) as reproducible, headless scenarios, and the random
// campaign that stresses the same controller with thousands of drawn situations.
//
// A ScenarioSpec is plain data: the initial posture, timed target events, an optional walk,
// the virtual segments. A ScenarioRun steps it in lockstep (controller, then simulator) and
// keeps the metrics every pass criterion reads. No file I/O here: `pointguard scenario`
// writes log.csv and summary.json from the run's accessors.

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pointguard/control/controller.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/robot_sim/control_loop.h"
#include "pointguard/robot_sim/kinematic_sim.h"
#include "pointguard/robot_sim/walking.h"

namespace pointguard::robot_sim {

// "At time t, hand `hand` gets goal p_W" (or the gaze point, when `gaze`).
struct TargetEvent {
  double t = 0.0;  // s
  control::Hand hand = control::Hand::kRight;
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // m
  bool gaze = false;
};

struct HeldObject {
  control::Hand hand = control::Hand::kRight;
  control::Capsule capsule_L;  // in the hand link's frame
};

struct ScenarioSpec {
  std::string name;
  std::string description;
  double duration = 5.0;  // s
  std::map<std::string, double> initial;  // joint name -> value; the rest stay at rest
  std::vector<TargetEvent> events;        // sorted by t
  std::optional<WalkCommand> walk;
  bool gaze_capsules = false;
  std::optional<HeldObject> object;
  std::map<std::string, double> gains;    // controller overrides by ControllerConfig name
  std::uint64_t seed = 0;                 // random trials: the seed that made them
};

// What one tick did, for logs and criteria.
struct TickRecord {
  std::int64_t tick = 0;
  std::int64_t t_ns = 0;
  double step_time_us = 0.0;   // wall time of Controller::Step (not used by the control)
  double clearance_m = 0.0;    // smallest gaze-line clearance of the arms (+inf when no target)
  bool gaze_line_active = false;  // a hand is beyond grasp radius: the line of sight matters
  double object_distance_m = 0.0; // held object to its pairs (+inf without an object)
};

// The control loop's metrics (min_distance_m over every evaluated pair, virtual segments
// included; min_gaze_clearance_m the arms against the lines of sight) and the per-tick series
// of a scenario. Invariant: ticks == number of Tick() calls that returned true.
struct ScenarioMetrics : LoopMetrics {
  std::array<double, 2> final_error_m{};  // |hand tip - goal| at the end, right and left
  std::vector<double> step_times_us;    // one per tick
  std::vector<double> joint_acceleration;  // rad/s^2, per tick: max over joints of |qddot|
  std::vector<double> joint_jerk;          // rad/s^3, per tick: max over joints
  std::vector<std::int64_t> switch_ticks;  // ticks counted in pair_switches
};

// Peak joint acceleration and jerk within +-window ticks of each closest-pair switch: the
// smoothness measure of the paper's Sec. V weakness (paper vs multi-pair).
struct SwitchSmoothness {
  std::int64_t switches = 0;
  double peak_acceleration = 0.0;  // rad/s^2
  double peak_jerk = 0.0;          // rad/s^3
};
SwitchSmoothness SmoothnessAroundSwitches(const ScenarioMetrics& metrics, int window_ticks = 10);

class ScenarioRun {
 public:
  // Throws std::runtime_error naming the offending field (unknown joint or gain, ...).
  ScenarioRun(const control::RobotModel& model, const ScenarioSpec& spec,
              const control::ControllerConfig& config);

  // One control tick: events due, walking, Controller::Step, integration. False when done.
  bool Tick();
  void RunToEnd() { while (Tick()) {} }

  const ScenarioSpec& spec() const { return spec_; }
  const control::Controller& controller() const { return loop_.controller(); }
  const control::StepResult& result() const { return loop_.result(); }
  const KinematicSim& sim() const { return loop_.sim(); }
  const TickRecord& record() const { return record_; }
  const ScenarioMetrics& metrics() const { return metrics_; }
  std::int64_t total_ticks() const { return total_ticks_; }
  double time() const { return static_cast<double>(loop_.sim().tick()) * loop_.sim().dt(); }
  // The q the controller saw in the last tick (before integration).
  const Eigen::VectorXd& q_stepped() const { return loop_.q_stepped(); }

 private:
  ScenarioSpec spec_;
  control::ControllerConfig config_;  // with the spec's gains
  ControlLoop loop_;
  size_t next_event_ = 0;
  std::int64_t total_ticks_ = 0;
  TickRecord record_;
  ScenarioMetrics metrics_;
};

// The built-in scenarios, in the paper's order.
struct ScenarioInfo {
  const char* name;
  const char* summary;
};
std::span<const ScenarioInfo> ScenarioCatalog();
// Throws std::runtime_error "unknown scenario 'x' (known: ...)".
ScenarioSpec MakeScenario(std::string_view name, const control::RobotModel& model);

// A random trial: target pairs inside the body, crossing, far outside or moving; a random
// collision-free initial posture; walking on or off. The same seed gives the same trial.
ScenarioSpec MakeRandomTrial(std::uint64_t seed, const control::RobotModel& model);
// The seed of trial i of a campaign started with `seed` (each trial reruns alone with it).
std::uint64_t TrialSeed(std::uint64_t campaign_seed, std::int64_t trial);

}  // namespace pointguard::robot_sim
