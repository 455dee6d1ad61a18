#pragma once
// From the controller's state to the bridge's samples: the one place that knows both, so
// the bridge's API (samples.h) stays independent of control/. Allocation-free and
// exception-free: callable from the control thread every tick.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "pointguard/app/dds/samples.h"
#include "pointguard/control/collision_world.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::app::dds {

// Set-up: what a StatePublisher is built with.
std::vector<std::string> JointNames(const control::RobotModel& model);
std::vector<std::string> SegmentNames(const control::CollisionWorld& world);

// q and qdot (size N <= JointStateSample::kCapacity; larger models are cut to capacity, which
// the publisher then refuses as a joint-count mismatch).
void FillJointState(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, std::int64_t stamp_ns,
                    JointStateSample* out);

// The closest pair, d, f(d), F, the zone, the witness points (moved from W into B by X_BW)
// and the yellow-zone pairs (cut to CollisionStatusSample::kCapacity).
void FillCollisionStatus(const control::StepResult& result, const Eigen::Isometry3d& X_BW,
                         std::int64_t stamp_ns, CollisionStatusSample* out);

}  // namespace pointguard::app::dds
