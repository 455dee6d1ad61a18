#pragma once
// The self-collision matrix: which segment pairs are worth checking (docs/robot-model.md).
// Skipped, in this order: adjacent (a URDF joint connects them), rigid (no joint moves one
// without the other), disabled by the SRDF, in contact at the rest posture (as MoveIt's
// "Default"), and, when there is no SRDF, always or never in contact over sampled postures
// (as MoveIt's setup assistant).

#include <set>
#include <string>
#include <utility>
#include <vector>

#include "pointguard/control/robot_model.h"

namespace pointguard::robot_model {

enum class SkipReason { kAdjacent, kRigid, kSrdfDisabled, kInContactAtRest, kAlwaysInContact, kNeverInContact };
inline constexpr int kNumSkipReasons = 6;
const char* SkipReasonName(SkipReason reason);  // "adjacent", "rigid", "srdf", ...

using NamePair = std::pair<std::string, std::string>;
// The pair with the smaller name first, so that sets of pairs ignore order.
NamePair Canonical(const std::string& a, const std::string& b);

struct SkippedPair {
  std::string a, b;
  SkipReason reason = SkipReason::kAdjacent;
};

struct CollisionMatrixInput {
  std::set<NamePair> adjacent;        // segment names, canonical
  std::set<NamePair> srdf_disabled;   // segment names, canonical
  bool sample = false;                // no SRDF: skip pairs always or never in contact
  int samples = 10000;
  unsigned seed = 1;
};

struct CollisionMatrix {
  std::vector<NamePair> active;         // segment names, in segment order
  std::vector<SkippedPair> skipped;
  std::vector<NamePair> in_contact_at_rest;
  int samples = 0;                      // postures sampled (0 with an SRDF)
  int Count(SkipReason reason) const;
};

// Over every pair of the model's segments; postures are sampled uniformly within the limits of
// every joint but the heel's, with a seeded generator (the same seed gives the same matrix).
CollisionMatrix ComputeCollisionMatrix(const control::RobotModel& model, const CollisionMatrixInput& input);

// The smallest distance between two segments at configuration q (m, negative when they overlap).
double SegmentDistanceAt(const control::RobotModel& model, const Eigen::VectorXd& q, int a, int b);

}  // namespace pointguard::robot_model
