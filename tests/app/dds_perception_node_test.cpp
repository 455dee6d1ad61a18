// `pointguard perception-node` on its three sources, as a child process on loopback, with
// this test subscribing to what it publishes:
//   camera  perception's cv::VideoCapture source on image-sequence patterns (the code path
//           of a device), made from a dataset rendered here, calibrated by its sensor.yaml;
//   sim     the renderer in the loop, alone (the initial posture) and with a control node
//           whose published posture it renders from.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "dds_state_watch.h"
#include "dds_test_support.h"
#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/app/pipeline/sim_world.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/robot_sim/target_motion.h"
#include "support/scratch_dir.h"

namespace pointguard::app::dds {
namespace {

namespace fs = std::filesystem;
using testing::Child;

// Takes Targets for at most `timeout` until `count` messages with both targets arrived.
std::vector<TargetsSample> TakeTargets(Reader<TargetsSample>& reader, std::size_t count,
                                       std::chrono::milliseconds timeout) {
  std::vector<TargetsSample> all, taken;
  testing::WaitFor([&] {
    taken.clear();
    reader.Take(&taken);
    for (const auto& t : taken) {
      if (t.count == 2) all.push_back(t);
    }
    return all.size() >= count;
  }, timeout);
  return all;
}

// The latest position of target `id` in `messages`.
std::optional<Eigen::Vector3d> Latest(const std::vector<TargetsSample>& messages, std::uint32_t id, Hand hand) {
  for (auto m = messages.rbegin(); m != messages.rend(); ++m) {
    for (std::uint32_t i = 0; i < m->count; ++i) {
      if (m->targets[i].id == id && m->targets[i].hand == hand) return m->targets[i].p_BT;
    }
  }
  return std::nullopt;
}

TEST(DdsPerceptionNode, CameraSourceOnImageSequencesPublishesTheTargetsWhereTheyAre) {
  const pointguard::testing::ScratchDir scratch;
  GenerateOptions generate;
  generate.scenario = "static";
  generate.out = scratch.path() / "dataset";
  generate.duration_s = 1.0;
  ASSERT_EQ(GenerateDataset(generate).frames, 10u);
  // left_0000.png ... : a cv::VideoCapture image sequence, as a device would deliver frames.
  const datasets::EurocReader reader(generate.out);
  fs::create_directories(scratch.path() / "seq");
  for (std::size_t k = 0; k < reader.size(); ++k) {
    const datasets::StereoFrame frame = reader.Read(k);
    char name[32];
    std::snprintf(name, sizeof name, "%04zu.png", k);
    fs::copy_file(frame.left_path, scratch.path() / "seq" / ("left_" + std::string(name)));
    fs::copy_file(frame.right_path, scratch.path() / "seq" / ("right_" + std::string(name)));
  }
  std::map<int, Eigen::Vector3d> truth;
  for (const datasets::TargetPoint& p : reader.ground_truth()) truth[p.id] = p.p_BT;  // static: one place
  ASSERT_EQ(truth.size(), 2u);

  const std::uint32_t domain = testing::ClaimTestDomainId();
  Participant participant(domain, testing::LoopbackConfig());
  Reader<TargetsSample> targets(participant, kTargetsTopic);
  const std::string spec = (scratch.path() / "seq" / "left_%04d.png").string() + "," +
                           (scratch.path() / "seq" / "right_%04d.png").string();
  Child node({testing::PointguardBinary(), "perception-node", "--camera", spec, "--calibration",
              generate.out.string(), "--loop", "--domain", std::to_string(domain), "--dds-config",
              testing::LoopbackXmlPath()});
  const std::vector<TargetsSample> received = TakeTargets(targets, 5, std::chrono::milliseconds(20000));
  node.Stop();
  std::string report;
  ASSERT_EQ(node.Finish(std::chrono::seconds(20), &report), 0) << report;
  ASSERT_GE(received.size(), 5u) << "Targets with both tags from the camera source; node said: " << report;
  const auto right = Latest(received, 0, Hand::kRight);
  const auto left = Latest(received, 1, Hand::kLeft);
  ASSERT_TRUE(right && left) << "target 0 is the right hand's, 1 the left hand's";
  EXPECT_LT((*right - truth[0]).norm(), 0.02) << right->transpose() << " vs truth " << truth[0].transpose();
  EXPECT_LT((*left - truth[1]).norm(), 0.02) << left->transpose() << " vs truth " << truth[1].transpose();
  std::smatch frames;
  ASSERT_TRUE(std::regex_search(report, frames, std::regex("frames=([0-9]+) dropped_frames=0"))) << report;
  EXPECT_GE(static_cast<std::size_t>(std::stoi(frames[1])), received.size()) << "one Targets per frame: " << report;
}

TEST(DdsPerceptionNode, CameraSourceWithoutCalibrationIsRefused) {
  std::string report;
  Child node({testing::PointguardBinary(), "perception-node", "--camera", "0,1", "--domain", "230"});
  EXPECT_EQ(node.Finish(std::chrono::seconds(20), &report), 1) << "a camera needs --calibration";
}

TEST(DdsPerceptionNode, SimSourceRendersTheTargetsAndPublishesThemInB) {
  const std::uint32_t domain = testing::ClaimTestDomainId();
  Participant participant(domain, testing::LoopbackConfig());
  Reader<TargetsSample> targets(participant, kTargetsTopic);
  Child node({testing::PointguardBinary(), "perception-node", "--sim", "static", "--sim-duration", "2", "--loop",
              "--domain", std::to_string(domain), "--dds-config", testing::LoopbackXmlPath()});
  const std::vector<TargetsSample> received = TakeTargets(targets, 5, std::chrono::milliseconds(20000));
  node.Stop();
  std::string report;
  ASSERT_EQ(node.Finish(std::chrono::seconds(20), &report), 0) << report;
  ASSERT_GE(received.size(), 5u) << "Targets with both tags from the sim; node said: " << report;
  EXPECT_NE(report.find("robot_states=0"), std::string::npos) << "no control node: the initial posture " << report;

  // The truth: the static motion's targets in W; B = W (the heel at rest at the origin).
  const control::RobotModel model = robot_sim::LoadRobotModel(testing::HumanoidModelPath());
  Eigen::VectorXd q0 = model.rest_configuration();
  for (const auto& [joint, value] : robot_sim::kGeneratePosture) q0[model.JointIndex(joint)] = value;
  const SimWorld world(model, SimSettings{}, 10.0, "static", q0);
  control::KinematicsWorkspace ws(model);
  control::ForwardKinematics(model, q0, ws);
  const auto X_WT = world.TargetPoses(0.0);
  const auto right = Latest(received, 0, Hand::kRight);
  const auto left = Latest(received, 1, Hand::kLeft);
  ASSERT_TRUE(right && left);
  const Eigen::Vector3d p_BT0 = ws.X_WB().inverse() * X_WT[0].translation();
  const Eigen::Vector3d p_BT1 = ws.X_WB().inverse() * X_WT[1].translation();
  EXPECT_LT((*right - p_BT0).norm(), 0.02) << right->transpose() << " vs truth " << p_BT0.transpose();
  EXPECT_LT((*left - p_BT1).norm(), 0.02) << left->transpose() << " vs truth " << p_BT1.transpose();
}

TEST(DdsPerceptionNode, SimInTheLoopRendersThePostureTheControlNodePublishes) {
  const std::uint32_t domain = testing::ClaimTestDomainId();
  const std::string domain_text = std::to_string(domain);
  Participant participant(domain, testing::LoopbackConfig());
  testing::StateWatch watch(participant);
  Child control({testing::PointguardBinary(), "control-node", "--duration", "60", "--domain", domain_text,
                 "--dds-config", testing::LoopbackXmlPath(), "--targets", "0:right,1:left", "--model",
                 testing::HumanoidModelPath()});
  ASSERT_TRUE(watch.PollUntil([&] { return watch.state_count() > 0; }, std::chrono::milliseconds(10000)))
      << "no joint states from the control node";
  const Eigen::Vector3d p_rest = watch.RestHandTip(control::Hand::kRight);
  Child node({testing::PointguardBinary(), "perception-node", "--sim", "static", "--sim-duration", "4", "--loop",
              "--domain", domain_text, "--dds-config", testing::LoopbackXmlPath()});
  const bool followed = watch.PollUntil(
      [&] { return (watch.HandTip(watch.latest(), control::Hand::kRight) - p_rest).norm() > 0.05; },
      std::chrono::milliseconds(15000));
  node.Stop();
  std::string perception_report;
  ASSERT_EQ(node.Finish(std::chrono::seconds(20), &perception_report), 0) << perception_report;
  control.Stop();
  std::string control_report;
  ASSERT_EQ(control.Finish(std::chrono::seconds(20), &control_report), 0) << control_report;
  EXPECT_TRUE(followed) << "the right hand moves towards the rendered target: " << perception_report << control_report;
  std::smatch states;
  ASSERT_TRUE(std::regex_search(perception_report, states, std::regex("robot_states=([0-9]+)"))) << perception_report;
  EXPECT_GT(std::stoi(states[1]), 0) << "the renderer follows the control node's posture: " << perception_report;
  EXPECT_GT(watch.min_distance(), 0.0) << "no self-collision at any tick";
}

}  // namespace
}  // namespace pointguard::app::dds
