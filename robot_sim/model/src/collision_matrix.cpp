#include "pointguard/robot_model/collision_matrix.h"

#include <limits>
#include <random>

#include "pointguard/control/kinematics.h"

namespace pointguard::robot_model {
namespace {

using control::Primitive;

// Segment primitives posed in W for the workspace's configuration.
void PoseSegments(const control::RobotModel& model, const control::KinematicsWorkspace& ws,
                  std::vector<std::vector<Primitive>>& out) {
  const auto segments = model.segments();
  out.resize(segments.size());
  for (size_t s = 0; s < segments.size(); ++s) {
    const Eigen::Isometry3d& X = ws.X_WL(segments[s].link);
    out[s].clear();
    for (Primitive p : segments[s].primitives) {
      p.a = X * p.a;
      p.b = X * p.b;
      out[s].push_back(p);
    }
  }
}

double Distance(const std::vector<Primitive>& a, const std::vector<Primitive>& b) {
  double d = std::numeric_limits<double>::infinity();
  for (const Primitive& pa : a) {
    for (const Primitive& pb : b) d = std::min(d, control::PrimitiveDistance(pa, pb).distance);
  }
  return d;
}

}  // namespace

const char* SkipReasonName(SkipReason reason) {
  switch (reason) {
    case SkipReason::kAdjacent: return "adjacent";
    case SkipReason::kRigid: return "rigid";
    case SkipReason::kSrdfDisabled: return "srdf";
    case SkipReason::kInContactAtRest: return "in_contact_at_rest";
    case SkipReason::kAlwaysInContact: return "always_in_contact";
    case SkipReason::kNeverInContact: return "never_in_contact";
  }
  return "?";
}

NamePair Canonical(const std::string& a, const std::string& b) { return a < b ? NamePair{a, b} : NamePair{b, a}; }

int CollisionMatrix::Count(SkipReason reason) const {
  int n = 0;
  for (const SkippedPair& s : skipped) n += s.reason == reason ? 1 : 0;
  return n;
}

double SegmentDistanceAt(const control::RobotModel& model, const Eigen::VectorXd& q, int a, int b) {
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, q, ws);
  std::vector<std::vector<Primitive>> posed;
  PoseSegments(model, ws, posed);
  return Distance(posed[static_cast<size_t>(a)], posed[static_cast<size_t>(b)]);
}

CollisionMatrix ComputeCollisionMatrix(const control::RobotModel& model, const CollisionMatrixInput& input) {
  CollisionMatrix m;
  const auto segments = model.segments();
  const int n = model.num_joints();
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, model.rest_configuration(), ws);
  std::vector<std::vector<Primitive>> posed;
  PoseSegments(model, ws, posed);

  std::vector<std::pair<int, int>> candidates;
  for (size_t a = 0; a < segments.size(); ++a) {
    for (size_t b = a + 1; b < segments.size(); ++b) {
      const std::string& na = segments[a].name;
      const std::string& nb = segments[b].name;
      const NamePair key = Canonical(na, nb);
      if (input.adjacent.contains(key)) {
        m.skipped.push_back({na, nb, SkipReason::kAdjacent});
        continue;
      }
      bool relative = false;
      for (int j = 0; j < n && !relative; ++j) relative = model.Moves(j, segments[a].link) != model.Moves(j, segments[b].link);
      if (!relative) {
        m.skipped.push_back({na, nb, SkipReason::kRigid});
        continue;
      }
      if (input.srdf_disabled.contains(key)) {
        m.skipped.push_back({na, nb, SkipReason::kSrdfDisabled});
        continue;
      }
      if (Distance(posed[a], posed[b]) <= 0.0) {
        m.in_contact_at_rest.emplace_back(na, nb);
        m.skipped.push_back({na, nb, SkipReason::kInContactAtRest});
        continue;
      }
      candidates.emplace_back(static_cast<int>(a), static_cast<int>(b));
    }
  }

  std::vector<int> contacts(candidates.size(), 0);
  if (input.sample && !candidates.empty()) {
    m.samples = input.samples;
    std::mt19937_64 rng(input.seed);
    Eigen::VectorXd q = model.rest_configuration();
    for (int s = 0; s < input.samples; ++s) {
      for (int j = 0; j < n; ++j) {
        const control::Joint& joint = model.joint(j);
        if (joint.group == "heel") continue;  // moves every segment alike
        const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
        q[j] = joint.lower + u * (joint.upper - joint.lower);
      }
      control::ForwardKinematics(model, q, ws);
      PoseSegments(model, ws, posed);
      for (size_t c = 0; c < candidates.size(); ++c) {
        const auto [a, b] = candidates[c];
        if (Distance(posed[static_cast<size_t>(a)], posed[static_cast<size_t>(b)]) <= 0.0) ++contacts[c];
      }
    }
  }
  for (size_t c = 0; c < candidates.size(); ++c) {
    const std::string& na = segments[static_cast<size_t>(candidates[c].first)].name;
    const std::string& nb = segments[static_cast<size_t>(candidates[c].second)].name;
    if (input.sample && contacts[c] == input.samples) {
      m.skipped.push_back({na, nb, SkipReason::kAlwaysInContact});
    } else if (input.sample && contacts[c] == 0) {
      m.skipped.push_back({na, nb, SkipReason::kNeverInContact});
    } else {
      m.active.emplace_back(na, nb);
    }
  }
  return m;
}

}  // namespace pointguard::robot_model
