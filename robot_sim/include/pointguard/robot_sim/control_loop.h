#pragma once
// The one control loop of every driver (`scenario`, the run's closed loop, `control-node`):
//
//   walking pattern -> Controller::Step -> KinematicSim::Integrate -> metrics
//
// A driver gives goals to controller() before Tick() and reads tick() and metrics() after it
// for its own I/O (log rows, DDS samples, perception hand-offs): no callbacks, so the tick has
// no indirect call. Tick() allocates nothing and never throws; the constructor throws on a bad
// set-up (config, walking pattern).
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "pointguard/control/collision_world.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/robot_sim/kinematic_sim.h"
#include "pointguard/robot_sim/walking.h"

namespace pointguard::robot_sim {

// Measurements beyond the step's own result. Each is one more pass over some pairs, so a
// driver asks only for what it reports.
struct LoopMeasures {
  bool self_distance = false;     // the robot's own pairs (the model's), virtual segments apart
  bool virtual_distance = false;  // the added segments' pairs (gaze capsules, held objects) while on
  bool line_of_sight = false;     // the arms against each goal's line of sight, avoided or not
};

struct ControlLoopOptions {
  std::optional<WalkCommand> walk;  // walks from q0's heel pose
  LoopMeasures measures;
};

// What the last Tick measured. Distances are +inf when nothing was measured.
struct LoopTick {
  std::int64_t step_time_ns = 0;  // wall time of Controller::Step (never used by the control)
  bool pair_switched = false;     // the closest pair changed while d < d_safe
  double acceleration_peak = 0.0; // rad/s^2, max over joints of |qddot| (0 on the first tick)
  double jerk_peak = 0.0;         // rad/s^3 (0 on the first two ticks)
  double self_distance_m = 0.0;   // LoopMeasures::self_distance
  bool self_evaluated = false;
  double virtual_distance_m = 0.0;  // LoopMeasures::virtual_distance
  double line_of_sight_m = 0.0;     // LoopMeasures::line_of_sight: smallest arm clearance
  bool line_of_sight_active = false;  // some hand is beyond grasp_radius: its line of sight matters
  double object_distance_m = 0.0;     // MeasureHeldObject: the object against its pairs
};

// Over all ticks. Invariant: ticks == number of Tick() calls; a minimum is +inf until measured;
// joint_limit_violations == position_clamps + velocity_clamps.
struct LoopMetrics {
  std::int64_t ticks = 0;
  std::int64_t invalid_steps = 0;     // Step() statuses other than ok
  std::int64_t nan_count = 0;         // one per tick whose qdot, and one per tick whose q, had a NaN/inf
  double min_distance_m = 0.0;        // the closest pair each step evaluated, virtual segments included
  std::int64_t penetrations = 0;      // ticks with that pair at d < 0
  std::int64_t pair_switches = 0;     // ticks where the closest pair changed while d < d_safe
  double peak_joint_acceleration = 0.0;  // rad/s^2, max over joints and ticks
  double peak_joint_jerk = 0.0;          // rad/s^3
  double min_self_distance_m = 0.0;      // LoopMeasures::self_distance
  std::int64_t self_penetrations = 0;    // ticks with a robot pair at d < 0
  double min_virtual_distance_m = 0.0;   // LoopMeasures::virtual_distance
  double min_gaze_clearance_m = 0.0;     // LoopMeasures::line_of_sight, over ticks it was active
  double min_object_distance_m = 0.0;    // MeasureHeldObject
  std::int64_t position_clamps = 0;      // the simulator's, walking's heel included
  std::int64_t velocity_clamps = 0;
  std::int64_t joint_limit_violations = 0;
};

class ControlLoop {
 public:
  // Starts at q0 (clamped into the limits). Throws on a bad config or walk command.
  ControlLoop(const control::RobotModel& model, const control::ControllerConfig& config,
              const Eigen::VectorXd& q0, const ControlLoopOptions& options = {});

  // Measures the distance of the object `hand` holds (AttachObject) to its pairs, every tick.
  void MeasureHeldObject(control::Hand hand);

  // One control period: the walk at t_walk_s (s on the walk's clock), Step at the resulting q,
  // integration of its qdot (of zero when `move` is false: the robot holds), measurements.
  const LoopTick& Tick(double t_walk_s, bool move = true);

  control::Controller& controller() { return controller_; }
  const control::Controller& controller() const { return controller_; }
  const control::StepResult& result() const { return controller_.result(); }
  const KinematicSim& sim() const { return sim_; }
  // The q the controller saw in the last tick (before integration).
  const Eigen::VectorXd& q_stepped() const { return q_stepped_; }
  const LoopTick& tick() const { return tick_; }
  const LoopMetrics& metrics() const { return metrics_; }

 private:
  void MeasureSmoothness(const control::StepResult& r);
  void MeasurePairs();
  void MeasureLineOfSight(const control::StepResult& r);

  const control::RobotModel& model_;
  control::Controller controller_;
  KinematicSim sim_;
  std::optional<WalkingPattern> walking_;
  LoopMeasures measures_;
  std::size_t num_robot_pairs_ = 0;  // the world's pair list starts with the model's pairs
  std::vector<int> arm_segments_;    // segments an avoidance joint moves (line of sight)
  int camera_point_ = -1;
  std::vector<control::SegmentPair> object_pairs_;
  control::CollisionReport self_report_;
  control::CollisionReport virtual_report_;
  Eigen::VectorXd q_stepped_;
  Eigen::VectorXd hold_;  // zero: the qdot of a tick that does not move
  Eigen::VectorXd qdot_prev_, acc_, acc_prev_, jerk_;
  int prev_a_ = -1, prev_b_ = -1;  // the closest pair of the last tick with d < d_safe
  LoopTick tick_;
  LoopMetrics metrics_;
};

}  // namespace pointguard::robot_sim
