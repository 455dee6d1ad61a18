#include "pointguard/control/robot_model.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numeric>

namespace pointguard::control {
namespace {

using Eigen::Isometry3d;
using Eigen::Vector3d;

// Shortest round-trip text of a number, so that messages show the value as written.
std::string Num(double x) {
  char buffer[32];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), x);
  return std::string(buffer, result.ptr);
}

std::string Quote(std::string_view s) { return "'" + std::string(s) + "'"; }

std::string Index(std::string_view field, size_t i) {
  return std::string(field) + "[" + std::to_string(i) + "]";
}

[[noreturn]] void Fail(const std::string& path, const std::string& what) {
  throw ModelError(path + ": " + what);
}

void CheckFinite(const std::string& path, double x) {
  if (!std::isfinite(x)) Fail(path, Num(x) + " is not finite");
}

void CheckFinite(const std::string& path, const Vector3d& v) {
  for (int k = 0; k < 3; ++k) CheckFinite(Index(path, static_cast<size_t>(k)), v[k]);
}

void CheckPositive(const std::string& path, double x) {
  CheckFinite(path, x);
  if (!(x > 0.0)) Fail(path, Num(x) + " is not positive");
}

// Index of `name` in `names`, or -1.
template <typename T>
int FindByName(const std::vector<T>& items, std::string_view name) {
  for (size_t i = 0; i < items.size(); ++i) {
    if (items[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

template <typename T>
void CheckNames(std::string_view field, const std::vector<T>& items) {
  for (size_t i = 0; i < items.size(); ++i) {
    const std::string path = Index(field, i) + ".name";
    if (items[i].name.empty()) Fail(path, "must not be empty");
    for (size_t j = 0; j < i; ++j) {
      if (items[j].name == items[i].name) {
        Fail(path, Quote(items[i].name) + " is a duplicate of " + Index(field, j) + ".name");
      }
    }
  }
}

// Rotation from fixed-axis roll (x), pitch (y), yaw (z), applied in that order (URDF).
Eigen::Matrix3d RotationFromRpy(const Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy[2], Vector3d::UnitZ()) * Eigen::AngleAxisd(rpy[1], Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy[0], Vector3d::UnitX()))
      .toRotationMatrix();
}

}  // namespace

const char* JointRoleName(JointRole role) {
  switch (role) {
    case JointRole::kBase: return "base";
    case JointRole::kBody: return "body";
    case JointRole::kGaze: return "gaze";
    case JointRole::kLimb: return "limb";
  }
  return "limb";
}

RobotModel::RobotModel(const RobotDescription& d) : name_(d.name), parameters_(d.parameters) {
  const size_t n = d.joints.size();
  if (n == 0) Fail("joints", "the model has no joints");
  CheckNames("joints", d.joints);
  CheckNames("segments", d.segments);
  CheckNames("points", d.points);

  // Resolves a link name; "" is the world.
  auto link_of = [&](const std::string& path, const std::string& name) {
    if (name.empty()) return kWorld;
    const int j = FindByName(d.joints, name);
    if (j < 0) Fail(path, Quote(name) + " is not a joint");
    return j;
  };

  joints_.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const JointDescription& jd = d.joints[i];
    const std::string path = Index("joints", i);
    Joint& joint = joints_[i];
    joint.name = jd.name;
    joint.parent = link_of(path + ".parent", jd.parent);
    if (joint.parent == static_cast<int>(i)) Fail(path + ".parent", Quote(jd.parent) + " is the joint itself");
    joint.type = jd.type;
    CheckFinite(path + ".axis", jd.axis);
    if (jd.axis.norm() < 1e-9) Fail(path + ".axis", "has zero length");
    joint.axis = jd.axis.normalized();
    CheckFinite(path + ".origin.xyz", jd.origin_xyz);
    CheckFinite(path + ".origin.rpy", jd.origin_rpy);
    joint.X_PJ0.setIdentity();
    joint.X_PJ0.linear() = RotationFromRpy(jd.origin_rpy);
    joint.X_PJ0.translation() = jd.origin_xyz;
    CheckFinite(path + ".limits.lower", jd.lower);
    CheckFinite(path + ".limits.upper", jd.upper);
    if (jd.lower > jd.upper) {
      Fail(path + ".limits.lower", Num(jd.lower) + " is above upper " + Num(jd.upper));
    }
    CheckPositive(path + ".limits.velocity", jd.velocity);
    CheckFinite(path + ".rest", jd.rest);
    if (jd.rest < jd.lower || jd.rest > jd.upper) {
      Fail(path + ".rest", Num(jd.rest) + " is outside the limits [" + Num(jd.lower) + ", " + Num(jd.upper) + "]");
    }
    joint.centre = jd.centre.value_or(0.5 * (jd.lower + jd.upper));
    CheckFinite(path + ".centre", joint.centre);
    if (joint.centre < jd.lower || joint.centre > jd.upper) {
      Fail(path + ".centre", Num(joint.centre) + " is outside the limits [" + Num(jd.lower) + ", " + Num(jd.upper) + "]");
    }
    joint.lower = jd.lower;
    joint.upper = jd.upper;
    joint.velocity = jd.velocity;
    joint.rest = jd.rest;
    joint.group = jd.group;
    joint.role = jd.role;
    joint.avoidance = jd.avoidance;
  }

  // Topological order; a joint reached again while its own chain is being walked closes a cycle.
  std::vector<int> state(n, 0);  // 0 unvisited, 1 on the current chain, 2 done
  for (size_t start = 0; start < n; ++start) {
    std::vector<int> chain;
    int j = static_cast<int>(start);
    while (j != kWorld && state[static_cast<size_t>(j)] == 0) {
      state[static_cast<size_t>(j)] = 1;
      chain.push_back(j);
      j = joints_[static_cast<size_t>(j)].parent;
    }
    if (j != kWorld && state[static_cast<size_t>(j)] == 1) {
      std::string loop = joints_[static_cast<size_t>(j)].name;
      int k = joints_[static_cast<size_t>(j)].parent;
      while (k != j) {
        loop += " -> " + joints_[static_cast<size_t>(k)].name;
        k = joints_[static_cast<size_t>(k)].parent;
      }
      loop += " -> " + joints_[static_cast<size_t>(j)].name;
      Fail(Index("joints", static_cast<size_t>(j)) + ".parent",
           Quote(d.joints[static_cast<size_t>(j)].parent) + " closes a kinematic cycle (" + loop + ")");
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
      state[static_cast<size_t>(*it)] = 2;
      topological_order_.push_back(*it);
    }
  }

  moves_.assign(n * n, 0);
  support_.resize(n);
  for (const int link : topological_order_) {
    const int parent = joints_[static_cast<size_t>(link)].parent;
    if (parent != kWorld) support_[static_cast<size_t>(link)] = support_[static_cast<size_t>(parent)];
    support_[static_cast<size_t>(link)].push_back(link);
    for (const int j : support_[static_cast<size_t>(link)]) moves_[static_cast<size_t>(link) * n + static_cast<size_t>(j)] = 1;
  }

  base_link_ = link_of("base", d.base);
  upper_body_link_ = link_of("upper_body", d.upper_body);

  segments_.resize(d.segments.size());
  for (size_t i = 0; i < d.segments.size(); ++i) {
    const SegmentDescription& sd = d.segments[i];
    const std::string path = Index("segments", i);
    segments_[i].name = sd.name;
    segments_[i].link = link_of(path + ".parent", sd.parent);
    if (sd.primitives.empty()) Fail(path + ".primitives", "a segment needs at least one sphere or capsule");
    for (size_t k = 0; k < sd.primitives.size(); ++k) {
      const Primitive& p = sd.primitives[k];
      const std::string ppath = Index(path + ".primitives", k);
      if (p.kind == Primitive::Kind::kSphere) {
        CheckFinite(ppath + ".center", p.a);
      } else {
        CheckFinite(ppath + ".a", p.a);
        CheckFinite(ppath + ".b", p.b);
      }
      CheckPositive(ppath + ".radius", p.radius);
      Primitive stored = p;
      if (stored.kind == Primitive::Kind::kSphere) stored.b = stored.a;
      segments_[i].primitives.push_back(stored);
    }
  }

  points_.resize(d.points.size());
  for (size_t i = 0; i < d.points.size(); ++i) {
    const std::string path = Index("points", i);
    points_[i].name = d.points[i].name;
    points_[i].link = link_of(path + ".parent", d.points[i].parent);
    CheckFinite(path + ".xyz", d.points[i].p_LP);
    points_[i].p_LP = d.points[i].p_LP;
  }

  // Listed pairs are validated in every mode, so that a typo never goes unnoticed.
  std::vector<SegmentPair> listed;
  for (size_t i = 0; i < d.pairs.size(); ++i) {
    const std::string path = Index("collision_pairs.pairs", i);
    SegmentPair pair;
    const std::string* names[2] = {&d.pairs[i].first, &d.pairs[i].second};
    int* ids[2] = {&pair.a, &pair.b};
    for (size_t k = 0; k < 2; ++k) {
      *ids[k] = FindByName(d.segments, *names[k]);
      if (*ids[k] < 0) Fail(Index(path, k), Quote(*names[k]) + " is not a segment");
    }
    if (pair.a == pair.b) Fail(path, "pairs segment " + Quote(*names[0]) + " with itself");
    for (size_t j = 0; j < listed.size(); ++j) {
      if ((listed[j].a == pair.a && listed[j].b == pair.b) || (listed[j].a == pair.b && listed[j].b == pair.a)) {
        Fail(path, "[" + *names[0] + ", " + *names[1] + "] is a duplicate of " + Index("collision_pairs.pairs", j));
      }
    }
    listed.push_back(pair);
  }

  if (d.pair_selection == PairSelection::kListed) {
    pairs_ = std::move(listed);
  } else {
    // Pose every link at rest, then keep each pair whose segments can move relative to each
    // other (some joint moves exactly one of them) and are apart at rest (touching ones are
    // neighbours by construction, such as an upper arm and its forearm).
    std::vector<Isometry3d> X_WL(n);
    for (const int j : topological_order_) {
      const Joint& joint = joints_[static_cast<size_t>(j)];
      const Isometry3d X_PJ = JointTransform(joint, joint.rest);
      X_WL[static_cast<size_t>(j)] = joint.parent == kWorld ? X_PJ : X_WL[static_cast<size_t>(joint.parent)] * X_PJ;
    }
    auto pose = [&](int link) { return link == kWorld ? Isometry3d::Identity() : X_WL[static_cast<size_t>(link)]; };
    for (size_t a = 0; a < segments_.size(); ++a) {
      for (size_t b = a + 1; b < segments_.size(); ++b) {
        const int la = segments_[a].link;
        const int lb = segments_[b].link;
        bool relative_motion = false;
        for (size_t j = 0; j < n; ++j) {
          relative_motion |= Moves(static_cast<int>(j), la) != Moves(static_cast<int>(j), lb);
        }
        if (!relative_motion) continue;
        double closest = std::numeric_limits<double>::infinity();
        for (const Primitive& pa : segments_[a].primitives) {
          for (const Primitive& pb : segments_[b].primitives) {
            Primitive wa = pa, wb = pb;
            wa.a = pose(la) * pa.a;
            wa.b = pose(la) * pa.b;
            wb.a = pose(lb) * pb.a;
            wb.b = pose(lb) * pb.b;
            closest = std::min(closest, PrimitiveDistance(wa, wb).distance);
          }
        }
        if (closest > 0.0) pairs_.push_back({static_cast<int>(a), static_cast<int>(b)});
      }
    }
  }

  // Roles: the end-effectors and their limbs, the camera, the torso.
  std::vector<std::string> ee_names;
  for (size_t e = 0; e < d.end_effectors.size(); ++e) {
    const EndEffectorDescription& ed = d.end_effectors[e];
    const std::string path = Index("end_effectors", e);
    if (ed.name.empty()) Fail(path + ".name", "must not be empty");
    for (size_t k = 0; k < e; ++k) {
      if (d.end_effectors[k].name == ed.name) Fail(path + ".name", Quote(ed.name) + " is a duplicate of " + Index("end_effectors", k) + ".name");
    }
    EndEffector ee;
    ee.name = ed.name;
    ee.tip_point = FindByName(d.points, ed.tip);
    if (ee.tip_point < 0) Fail(path + ".tip", Quote(ed.tip) + " is not a point");
    ee.link = points_[static_cast<size_t>(ee.tip_point)].link;
    if (ee.link == kWorld) Fail(path + ".tip", Quote(ed.tip) + " is fixed in the world, not on a limb");
    if (ed.limb.empty()) {
      // Up the tip's chain to the last avoidance joint: a wrist of any number of joints keeps
      // the forearm in the limb.
      for (int link = ee.link; link != kWorld; link = joints_[static_cast<size_t>(link)].parent) {
        ee.limb_links.push_back(link);
        for (size_t s = 0; s < segments_.size(); ++s) {
          if (segments_[s].link == link) ee.limb_segments.push_back(static_cast<int>(s));
        }
        if (joints_[static_cast<size_t>(link)].avoidance) break;
      }
    } else {
      for (size_t k = 0; k < ed.limb.size(); ++k) {
        const int s = FindByName(d.segments, ed.limb[k]);
        if (s < 0) Fail(Index(path + ".limb", k), Quote(ed.limb[k]) + " is not a segment");
        ee.limb_segments.push_back(s);
        const int link = segments_[static_cast<size_t>(s)].link;
        if (std::find(ee.limb_links.begin(), ee.limb_links.end(), link) == ee.limb_links.end()) ee.limb_links.push_back(link);
      }
    }
    end_effectors_.push_back(std::move(ee));
  }
  if (!d.camera.point.empty()) {
    camera_.point = FindByName(d.points, d.camera.point);
    if (camera_.point < 0) Fail("camera.point", Quote(d.camera.point) + " is not a point");
  }
  CheckFinite("camera.optical_axis", d.camera.optical_axis_L);
  if (d.camera.optical_axis_L.norm() < 1e-9) Fail("camera.optical_axis", "has zero length");
  camera_.optical_axis_L = d.camera.optical_axis_L.normalized();
  if (d.torso.segments.empty()) {
    for (size_t s = 0; s < segments_.size(); ++s) {
      if (segments_[s].link == upper_body_link_) torso_segments_.push_back(static_cast<int>(s));
    }
  } else {
    for (size_t k = 0; k < d.torso.segments.size(); ++k) {
      const int s = FindByName(d.segments, d.torso.segments[k]);
      if (s < 0) Fail(Index("torso.segments", k), Quote(d.torso.segments[k]) + " is not a segment");
      torso_segments_.push_back(s);
    }
  }
  CheckFinite("torso.forward", d.torso.forward_U);
  if (d.torso.forward_U.norm() < 1e-9) Fail("torso.forward", "has zero length");
  torso_forward_U_ = d.torso.forward_U.normalized();

  CheckFinite("parameters.d_a", parameters_.d_a);
  CheckFinite("parameters.d_b", parameters_.d_b);
  if (parameters_.d_b < 0.0) Fail("parameters.d_b", Num(parameters_.d_b) + " is negative");
  if (!(parameters_.d_b < parameters_.d_a)) {
    Fail("parameters.d_b", Num(parameters_.d_b) + " is not below d_a " + Num(parameters_.d_a));
  }
  CheckPositive("parameters.k", parameters_.k);
  for (const auto& [gain, value] : parameters_.gains) CheckFinite("parameters.gains." + gain, value);

  for (size_t i = 0; i < n; ++i) {
    const Joint& joint = joints_[i];
    if (joint.avoidance) avoidance_joints_.push_back(static_cast<int>(i));
    role_joints_[static_cast<size_t>(joint.role)].push_back(static_cast<int>(i));
    if (joint.group.empty()) continue;
    auto it = std::find_if(groups_.begin(), groups_.end(), [&](const auto& g) { return g.first == joint.group; });
    if (it == groups_.end()) {
      groups_.emplace_back(joint.group, std::vector<int>{});
      it = groups_.end() - 1;
    }
    it->second.push_back(static_cast<int>(i));
  }
  all_joints_.resize(n);
  std::iota(all_joints_.begin(), all_joints_.end(), 0);

  const auto ni = static_cast<Eigen::Index>(n);
  lower_.resize(ni);
  upper_.resize(ni);
  velocity_.resize(ni);
  rest_.resize(ni);
  centre_.resize(ni);
  for (size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    lower_[k] = joints_[i].lower;
    upper_[k] = joints_[i].upper;
    velocity_[k] = joints_[i].velocity;
    rest_[k] = joints_[i].rest;
    centre_[k] = joints_[i].centre;
  }
}

int RobotModel::FindJoint(std::string_view name) const { return FindByName(joints_, name); }
int RobotModel::FindSegment(std::string_view name) const { return FindByName(segments_, name); }
int RobotModel::FindPoint(std::string_view name) const { return FindByName(points_, name); }

int RobotModel::JointIndex(std::string_view name) const {
  const int i = FindJoint(name);
  if (i < 0) throw ModelError(name_ + ": " + Quote(name) + " is not a joint");
  return i;
}

int RobotModel::SegmentIndex(std::string_view name) const {
  const int i = FindSegment(name);
  if (i < 0) throw ModelError(name_ + ": " + Quote(name) + " is not a segment");
  return i;
}

int RobotModel::PointIndex(std::string_view name) const {
  const int i = FindPoint(name);
  if (i < 0) throw ModelError(name_ + ": " + Quote(name) + " is not a point");
  return i;
}

std::span<const int> RobotModel::GroupJoints(std::string_view group) const {
  for (const auto& [name, indices] : groups_) {
    if (name == group) return indices;
  }
  throw ModelError(name_ + ": no joint is in group " + Quote(group));
}

std::span<const int> RobotModel::support(int link) const {
  if (link == kWorld) return {};
  return support_[static_cast<size_t>(link)];
}

}  // namespace pointguard::control
