// FK plus both hand Jacobians on TALOS: pointguard's kinematics on the imported model against
// Orocos KDL on a tree built from the same URDF (urdfdom), side by side in one run.
//
// pointguard: ForwardKinematics (every link of the 21-joint model) + PointJacobian of both
// hand tips (3 x 21 each). KDL: ChainFkSolverPos_recursive (the tip pose) and
// ChainJntToJacSolver (6 x 9: torso 2 + arm 7) for both base_link -> hand-tip chains. The
// last line prints KDL's time over pointguard's, from the medians of this run (wall and CPU);
// both sides are checked to give the same tip positions before timing.
#include <benchmark/benchmark.h>

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/tree.hpp>
#include <urdf_parser/urdf_parser.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>
#include <vector>

#include "pointguard/control/kinematics.h"
#include "pointguard/robot_model/import.h"

namespace {

using namespace pointguard;
namespace fs = std::filesystem;

const fs::path kTalos = fs::path(POINTGUARD_SOURCE_DIR) / "robot_sim/robots/talos/talos.yaml";

KDL::Frame ToKdl(const urdf::Pose& p) {
  return KDL::Frame(KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
                    KDL::Vector(p.position.x, p.position.y, p.position.z));
}

// The URDF's tree as KDL segments, as kdl_parser builds it: each joint's origin is the
// segment's frame, its axis expressed in the parent.
void AddChildren(const urdf::ModelInterface& urdf, const urdf::Link& link, KDL::Tree& tree) {
  for (const urdf::JointSharedPtr& j : link.child_joints) {
    const KDL::Frame F = ToKdl(j->parent_to_joint_origin_transform);
    const KDL::Vector axis = F.M * KDL::Vector(j->axis.x, j->axis.y, j->axis.z);
    KDL::Joint joint(j->name, KDL::Joint::None);
    if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
      joint = KDL::Joint(j->name, F.p, axis, KDL::Joint::RotAxis);
    } else if (j->type == urdf::Joint::PRISMATIC) {
      joint = KDL::Joint(j->name, F.p, axis, KDL::Joint::TransAxis);
    }
    tree.addSegment(KDL::Segment(j->child_link_name, joint, F), link.name);
    AddChildren(urdf, *urdf.getLink(j->child_link_name), tree);
  }
}

struct Fixture {
  robot_model::ImportedRobot robot = robot_model::ImportRobot(kTalos);
  control::RobotModel model{robot.description};
  control::KinematicsWorkspace ws{model};
  int tips[2] = {model.PointIndex("r_hand_tip"), model.PointIndex("l_hand_tip")};
  Eigen::Matrix3Xd J[2] = {Eigen::Matrix3Xd::Zero(3, model.num_joints()), Eigen::Matrix3Xd::Zero(3, model.num_joints())};

  KDL::Chain chains[2];
  std::vector<std::vector<int>> chain_joints{2};  // model index of each KDL chain joint
  std::vector<KDL::JntArray> kdl_q{2};
  std::vector<KDL::Jacobian> kdl_J{2};
  KDL::Frame kdl_tip[2];
  std::unique_ptr<KDL::ChainFkSolverPos_recursive> fk[2];
  std::unique_ptr<KDL::ChainJntToJacSolver> jac[2];

  std::vector<Eigen::VectorXd> configurations;

  Fixture() {
    const auto urdf = urdf::parseURDFFile(UrdfPath());
    if (!urdf) throw std::runtime_error("cannot parse the TALOS URDF");
    KDL::Tree tree(urdf->getRoot()->name);
    AddChildren(*urdf, *urdf->getRoot(), tree);
    const char* hands[2] = {"arm_right_7_link", "arm_left_7_link"};
    const char* tip_names[2] = {"r_tip", "l_tip"};
    for (int h = 0; h < 2; ++h) {
      tree.addSegment(KDL::Segment(tip_names[h], KDL::Joint(KDL::Joint::None), KDL::Frame(KDL::Vector(0, 0, -0.22))), hands[h]);
      tree.getChain(urdf->getRoot()->name, tip_names[h], chains[h]);
      for (const KDL::Segment& s : chains[h].segments) {
        if (s.getJoint().getType() != KDL::Joint::None) chain_joints[static_cast<size_t>(h)].push_back(model.JointIndex(s.getJoint().getName()));
      }
      kdl_q[static_cast<size_t>(h)] = KDL::JntArray(chains[h].getNrOfJoints());
      kdl_J[static_cast<size_t>(h)] = KDL::Jacobian(chains[h].getNrOfJoints());
      fk[h] = std::make_unique<KDL::ChainFkSolverPos_recursive>(chains[h]);
      jac[h] = std::make_unique<KDL::ChainJntToJacSolver>(chains[h]);
    }
    std::mt19937_64 rng(11);
    for (int i = 0; i < 64; ++i) {
      Eigen::VectorXd q = model.rest_configuration();
      for (int j = 3; j < model.num_joints(); ++j) {
        q[j] = std::uniform_real_distribution<double>(model.joint(j).lower, model.joint(j).upper)(rng);
      }
      configurations.push_back(q);
    }
    // Same tips on both sides (B is base_height above W on ours).
    for (const Eigen::VectorXd& q : configurations) {
      RunPointguard(q);
      RunKdl(q);
      for (int h = 0; h < 2; ++h) {
        const Eigen::Vector3d ours = ws.PointInWorld(model.points()[static_cast<size_t>(tips[h])]) -
                                     Eigen::Vector3d(0, 0, robot.report.base_height);
        const Eigen::Vector3d theirs(kdl_tip[h].p.x(), kdl_tip[h].p.y(), kdl_tip[h].p.z());
        if ((ours - theirs).norm() > 1e-9) throw std::runtime_error("KDL and pointguard disagree on a hand tip");
      }
    }
  }

  static std::string UrdfPath() {
    return (kTalos.parent_path() / "example-robot-data/robots/talos_data/robots/talos_reduced.urdf").string();
  }

  void RunPointguard(const Eigen::VectorXd& q) {
    control::ForwardKinematics(model, q, ws);
    for (int h = 0; h < 2; ++h) {
      const control::BodyPoint& tip = model.points()[static_cast<size_t>(tips[h])];
      control::PointJacobian(model, ws, tip.link, ws.PointInWorld(tip), J[h]);
    }
  }

  void RunKdl(const Eigen::VectorXd& q) {
    for (size_t h = 0; h < 2; ++h) {
      for (size_t k = 0; k < chain_joints[h].size(); ++k) kdl_q[h](static_cast<unsigned>(k)) = q[chain_joints[h][k]];
      fk[h]->JntToCart(kdl_q[h], kdl_tip[h]);
      jac[h]->JntToJac(kdl_q[h], kdl_J[h]);
    }
  }
};

Fixture& Shared() {
  static Fixture f;
  return f;
}

void BM_TalosFkAndHandJacobians_Pointguard(benchmark::State& state) {
  Fixture& f = Shared();
  size_t i = 0;
  for (auto _ : state) {
    f.RunPointguard(f.configurations[i++ % f.configurations.size()]);
    benchmark::DoNotOptimize(f.J[0].data());
    benchmark::DoNotOptimize(f.J[1].data());
  }
}

void BM_TalosFkAndHandJacobians_Kdl(benchmark::State& state) {
  Fixture& f = Shared();
  size_t i = 0;
  for (auto _ : state) {
    f.RunKdl(f.configurations[i++ % f.configurations.size()]);
    benchmark::DoNotOptimize(f.kdl_J[0].data.data());
    benchmark::DoNotOptimize(f.kdl_J[1].data.data());
  }
}

BENCHMARK(BM_TalosFkAndHandJacobians_Pointguard)->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_TalosFkAndHandJacobians_Kdl)->Repetitions(5)->ReportAggregatesOnly(true);

// Prints the KDL / pointguard ratio of the medians after the table.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.aggregate_name != "median") continue;
      const std::string name = r.benchmark_name();
      if (name.find("_Pointguard") != std::string::npos) pointguard_ = r.GetAdjustedRealTime(), pointguard_cpu_ = r.GetAdjustedCPUTime();
      if (name.find("_Kdl") != std::string::npos) kdl_ = r.GetAdjustedRealTime(), kdl_cpu_ = r.GetAdjustedCPUTime();
    }
    ConsoleReporter::ReportRuns(runs);
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    if (pointguard_ > 0.0 && kdl_ > 0.0) {
      std::printf("TALOS FK + both hand Jacobians, medians: pointguard %.0f ns, KDL %.0f ns, KDL / pointguard = %.2fx "
                  "(CPU time: %.0f ns, %.0f ns, %.2fx)\n",
                  pointguard_, kdl_, kdl_ / pointguard_, pointguard_cpu_, kdl_cpu_, kdl_cpu_ / pointguard_cpu_);
    }
  }

 private:
  double pointguard_ = 0.0, kdl_ = 0.0, pointguard_cpu_ = 0.0, kdl_cpu_ = 0.0;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  Shared();  // import and cross-check before any timing
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
