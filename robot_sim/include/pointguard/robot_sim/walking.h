#pragma once
// The walking pattern generator: moves the heel frame B over the floor along a commanded
// straight walk and poses the leg segments (thighs, lower legs, feet) for each instant.
//
// The legs carry no controlled joints (the paper's collision avoidance cannot use them):
// the pattern sets the heel joints (x, y, yaw) directly and moves the leg segments within B
// through CollisionWorld::SetSegmentPose. Footsteps alternate, right foot first; each step
// lifts the swing foot on a sine arc while the heel frame follows the midpoint of the feet.
// The legs are posed by planar two-link inverse kinematics from the hip to the ankle
// (knees bend forward; a leg too short to reach is held straight towards the ankle).
//
// Construction looks up the heel joints and the leg segments (r_/l_ thigh, lower_leg, foot) by
// name and throws std::runtime_error naming a missing joint. A model without those segments (an
// imported robot whose legs are locked into its base) walks with rigid legs: only B moves. Evaluate
// and Apply allocate nothing and never throw.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "pointguard/control/collision_world.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::robot_sim {

struct WalkCommand {
  double distance = 1.5;      // m, along B's x axis at the start (paper Fig. 8: 1.5 m)
  double step_length = 0.2;   // m, how far each step moves the swing foot past the other
  double step_period = 0.8;   // s per step (ASIMO 2005: about 1.3 steps/s)
  double step_height = 0.04;  // m, swing-foot lift
  double start_time = 0.5;    // s
};

// The heel frame and the feet at one instant, in W.
struct WalkState {
  double t = 0.0;  // s, the instant Evaluate was asked for
  double heel_x = 0.0, heel_y = 0.0, heel_yaw = 0.0;  // m, m, rad
  std::array<Eigen::Vector3d, 2> p_W_foot;  // ankle-below points on the floor (+ lift); [0] right
  bool walking = false;  // a step is in progress
  bool done = false;     // the walk is complete
};

class WalkingPattern {
 public:
  // The walk starts from heel (x0, y0, yaw0).
  WalkingPattern(const control::RobotModel& model, const WalkCommand& command, double x0 = 0.0,
                 double y0 = 0.0, double yaw0 = 0.0);

  WalkState Evaluate(double t) const;
  // Writes the heel joints into q, poses the leg segments of `world` for `state` and sets
  // their velocities within B (SetSegmentVelocity), which the controller's velocity dampers
  // need: no joint of q moves the legs.
  void Apply(const WalkState& state, Eigen::Ref<Eigen::VectorXd> q, control::CollisionWorld& world) const;

  const WalkCommand& command() const { return command_; }
  int num_steps() const { return num_steps_; }
  double end_time() const { return command_.start_time + num_steps_ * command_.step_period; }
  std::array<int, 3> heel_joints() const { return {heel_x_, heel_y_, heel_yaw_}; }
  bool poses_legs() const { return poses_legs_; }

 private:
  struct Leg {
    int thigh = -1, lower_leg = -1, foot = -1;  // world segment indices
    Eigen::Vector3d p_BH, p_BK0, p_BA0;         // hip, knee, ankle at the standing pose
    double thigh_length = 0.0, shank_length = 0.0;
  };
  // X_BS of each leg's thigh, lower leg and foot segments ([leg][0..2]).
  using LegPoses = std::array<std::array<Eigen::Isometry3d, 3>, 2>;
  LegPoses Poses(const WalkState& state) const;
  // Foot x along the walking direction (m from the start) after `steps` completed steps.
  double FootAfter(int foot, int steps) const;

  WalkCommand command_;
  double x0_, y0_, yaw0_;
  int num_steps_ = 0;
  int heel_x_ = -1, heel_y_ = -1, heel_yaw_ = -1;
  std::array<Leg, 2> legs_;
  bool poses_legs_ = false;
};

}  // namespace pointguard::robot_sim
