#pragma once
// The collision world: the robot's segments plus extra segments added at set-up (a grasped
// object for the body schema, gaze-line capsules for occlusion avoidance), their current
// poses in W, and the evaluation of segment pairs.
//
// Set-up (constructor, AddSegment, AddPair) allocates and may throw. Everything else runs in
// the 200 Hz step: no allocation, no exceptions.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "pointguard/control/distance.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::control {

// The distance between two segments: the minimum over their primitive pairs.
// Invariant: p_WA - p_WB = distance * nhat_BA_W, p_WA on segment a (fixed to link_a),
// p_WB on segment b (fixed to link_b), as in SignedDistance.
struct SegmentDistance {
  int segment_a = -1;
  int segment_b = -1;
  int link_a = kWorld;
  int link_b = kWorld;
  double distance = 0.0;                            // m, negative when overlapping
  Eigen::Vector3d p_WA = Eigen::Vector3d::Zero();    // m
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();    // m
  Eigen::Vector3d nhat_BA_W = Eigen::Vector3d::UnitZ();
};

// The outcome of evaluating a pair list. Invariant: when num_evaluated > 0, `closest` is the
// evaluated pair of smallest distance and near() holds every evaluated pair with distance <
// threshold, in pair-list order (at most capacity(); `truncated` says some were dropped).
// near_primitives() holds, for pairs of segments made of several primitives, every primitive
// pair other than the closest one with distance < the primitive threshold: a constraint on the
// closest primitives alone lets the next pair of the same two segments close in.
class CollisionReport {
 public:
  explicit CollisionReport(int capacity = 64);  // allocates once
  int num_evaluated = 0;  // pairs with both segments enabled
  SegmentDistance closest;
  bool truncated = false;
  std::span<const SegmentDistance> near() const { return {near_.data(), static_cast<size_t>(num_near_)}; }
  std::span<const SegmentDistance> near_primitives() const {
    return {near_primitives_.data(), static_cast<size_t>(num_near_primitives_)};
  }
  int capacity() const { return static_cast<int>(near_.size()); }

 private:
  friend class CollisionWorld;
  std::vector<SegmentDistance> near_;
  std::vector<SegmentDistance> near_primitives_;  // as many as near_
  int num_near_ = 0;
  int num_near_primitives_ = 0;
};

class CollisionWorld {
 public:
  // Copies the model's segments and collision pairs, and reserves room for extra segments,
  // their primitives and extra pairs, so that adding them never reallocates.
  explicit CollisionWorld(const RobotModel& model, int extra_segments = 8,
                          int extra_primitives = 32, int extra_pairs = 64);

  // Set-up: adds a segment fixed to `link` (kWorld for W) with primitives in the segment frame
  // S, which starts at the link frame (X_LS = identity). Returns its index. Throws
  // std::runtime_error on a duplicate name, an unknown link or exhausted capacity.
  int AddSegment(std::string_view name, int link, std::span<const Primitive> primitives,
                 bool enabled = true);
  // Set-up: appends a pair to the world's pair list. Throws on an unknown or equal index.
  void AddPair(int a, int b);

  int num_segments() const { return static_cast<int>(segments_.size()); }
  int FindSegment(std::string_view name) const;  // -1 when unknown
  const std::string& segment_name(int s) const { return segments_[static_cast<size_t>(s)].name; }
  int segment_link(int s) const { return segments_[static_cast<size_t>(s)].link; }
  bool enabled(int s) const { return segments_[static_cast<size_t>(s)].enabled; }
  std::span<const SegmentPair> pairs() const { return pairs_; }

  // Run time (no allocation, no exceptions; indices are asserted).
  void SetEnabled(int s, bool enabled);
  // Re-attaches segment s to another link (kWorld for W), e.g. a grasped object to a hand.
  void SetLink(int s, int link);
  // Moves segment s within its link: X_LS, e.g. the walking pattern placing a leg segment in B.
  void SetSegmentPose(int s, const Eigen::Isometry3d& X_LS);
  // The velocity of segment s within its link, which no joint of q explains (the walking legs):
  // v_L, the velocity of the segment's point at the link origin, and w_L, its angular velocity,
  // both in the link frame (m/s, rad/s). Zero until set; SetSegmentPose leaves it alone.
  void SetSegmentVelocity(int s, const Eigen::Vector3d& v_L, const Eigen::Vector3d& w_L);
  // The velocity in W of the point p_W fixed to segment s, relative to the segment's link, as
  // of the last UpdatePoses (zero for a segment that only its link moves).
  Eigen::Vector3d SegmentPointVelocity(int s, const Eigen::Vector3d& p_W) const;
  // Replaces primitive k of segment s (in the segment frame), e.g. a gaze line's ends.
  void SetPrimitive(int s, int k, const Primitive& primitive_S);
  int num_primitives(int s) const { return segments_[static_cast<size_t>(s)].count; }

  // Recomputes every segment's primitives in W from the link poses in ws.
  void UpdatePoses(const KinematicsWorkspace& ws);
  // The primitives of segment s in W as of the last UpdatePoses (for drawing and tests).
  std::span<const Primitive> WorldPrimitives(int s) const;

  // Distance between segments a and b at the last UpdatePoses (enabled or not).
  SegmentDistance Distance(int a, int b) const;
  // Evaluates `pairs` (skipping any with a disabled segment) into `report`.
  // Primitive pairs closer than `primitive_threshold` (none by default) go to near_primitives().
  void Evaluate(std::span<const SegmentPair> pairs, double threshold, CollisionReport& report,
                double primitive_threshold = -std::numeric_limits<double>::infinity()) const;
  // Evaluates the world's own pair list.
  void Evaluate(double threshold, CollisionReport& report,
                double primitive_threshold = -std::numeric_limits<double>::infinity()) const {
    Evaluate(pairs_, threshold, report, primitive_threshold);
  }

 private:
  // Appends the primitive pairs of closest's two segments, other than closest's own, that are
  // closer than `threshold`.
  void AddNearPrimitives(const SegmentDistance& closest, double threshold, CollisionReport& report) const;

  // A sphere and an axis-aligned box enclosing one primitive (or a segment), in W: the broad
  // phase. Their distances to another's bound the primitives' from below, so a pair is skipped
  // only where it cannot change a result. The sphere is tight for short primitives, the box for
  // long ones along the body's axes (an upper arm beside the torso), where a sphere is not.
  // After SetPrimitive, until UpdatePoses, r is infinite and the box is all of space: no bound.
  struct Bound {
    Eigen::Vector3d c_W = Eigen::Vector3d::Zero();
    double r = 0.0;
    Eigen::Vector3d lo_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d hi_W = Eigen::Vector3d::Zero();
  };
  struct Entry {
    std::string name;
    int link = kWorld;
    int first = 0;  // index of the first primitive in primitives_S_ / primitives_W_
    int count = 0;
    bool enabled = true;
    Eigen::Isometry3d X_LS = Eigen::Isometry3d::Identity();
    bool X_LS_identity = true;  // X_LS is exactly the identity (the common case)
    Eigen::Vector3d v_L = Eigen::Vector3d::Zero();  // m/s, SetSegmentVelocity
    Eigen::Vector3d w_L = Eigen::Vector3d::Zero();  // rad/s
    bool moving = false;                            // v_L or w_L non-zero
    Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // v_L and w_L in W, at the last UpdatePoses
    Eigen::Vector3d w_W = Eigen::Vector3d::Zero();
    Eigen::Vector3d p_WLo = Eigen::Vector3d::Zero();  // m, the link origin in W
    Eigen::Vector3d bound_c_S = Eigen::Vector3d::Zero();  // a sphere enclosing the primitives, in S
    double bound_r_S = 0.0;
    Bound bound_W = {};  // that sphere and the primitives' box, as of the last UpdatePoses
  };
  // Whether the bound on the distance of a's and b's primitives is below `limit`: 1 nm less than
  // the larger of the spheres' and the boxes' distances (rounding never lets a bound exceed the
  // exact distance, so a pair the bound skips could not even tie). Overlapping boxes bound
  // nothing (the primitives may overlap, and a signed distance goes below 0). No square roots,
  // the spheres first: they reject most far pairs, and the boxes those the spheres cannot.
  // (Scalar code: the broad phase runs this on every pair, and Eigen's temporaries keep the
  // compiler from inlining it.)
  [[gnu::always_inline]] static bool BoundBelow(const Bound& a, const Bound& b, double limit) {
    const double l = limit + 1e-9;
    const double s = l + a.r + b.r;  // the sphere bound is below limit iff |c_a - c_b| < s
    if (!(s > 0.0)) return false;
    const double dx = a.c_W.x() - b.c_W.x(), dy = a.c_W.y() - b.c_W.y(), dz = a.c_W.z() - b.c_W.z();
    if (dx * dx + dy * dy + dz * dz >= s * s) return false;
    const double gx = std::max(b.lo_W.x() - a.hi_W.x(), a.lo_W.x() - b.hi_W.x());
    const double gy = std::max(b.lo_W.y() - a.hi_W.y(), a.lo_W.y() - b.hi_W.y());
    const double gz = std::max(b.lo_W.z() - a.hi_W.z(), a.lo_W.z() - b.hi_W.z());
    // A positive gap is a positive bound: not below a limit <= 0, nor below one it reaches.
    if ((gx > 0.0 && gx >= l) || (gy > 0.0 && gy >= l) || (gz > 0.0 && gz >= l)) return false;
    const double px = std::max(gx, 0.0), py = std::max(gy, 0.0), pz = std::max(gz, 0.0);
    return px * px + py * py + pz * pz < l * l || !(px > 0.0 || py > 0.0 || pz > 0.0);
  }
  // The box of a primitive in W.
  static void SetBox(const Primitive& p_W, Bound& bound) {
    const Eigen::Vector3d r = Eigen::Vector3d::Constant(p_W.radius);
    bound.lo_W = p_W.a.cwiseMin(p_W.b) - r;
    bound.hi_W = p_W.a.cwiseMax(p_W.b) + r;
  }
  static void SetUnbounded(Bound& bound) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    bound.r = kInf;
    bound.lo_W = Eigen::Vector3d::Constant(-kInf);
    bound.hi_W = Eigen::Vector3d::Constant(kInf);
  }
  // The spheres of segment e's primitives and of the segment, from primitives_S_ (rigid motion
  // keeps their radii, so UpdatePoses only moves their centres).
  void ComputeBounds(Entry& e);
  int num_links_ = 0;
  std::vector<Entry> segments_;
  std::vector<Primitive> primitives_S_;  // in each segment's frame
  std::vector<Primitive> primitives_W_;  // in W
  std::vector<Bound> bounds_W_;          // one per primitive of primitives_W_
  std::vector<double> bound_r_S_;        // their radii from primitives_S_
  std::vector<SegmentPair> pairs_;
};

}  // namespace pointguard::control
