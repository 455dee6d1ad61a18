// The two-process deployment on loopback, with the real nodes: `pointguard control-node`
// and `pointguard perception-node` (on a small stereo dataset rendered here with the
// generator) as two child processes, and this test reading what they publish. Targets
// flow and the hand follows; perception is SIGKILLed (by its PID): the targets stop, the
// state keeps flowing, the hand returns to rest (the lost-target policy the node was
// given) with no self-collision; a new perception node starts and the hand follows again.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <regex>
#include <string>

#include "dds_state_watch.h"
#include "dds_test_support.h"
#include "pointguard/app/generate/dataset_generator.h"
#include "support/scratch_dir.h"

namespace pointguard::app::dds {
namespace {

using testing::Child;

double Number(const std::string& report, const std::string& key) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(report, m, std::regex(key + "=([0-9.]+)"))) << key << " in " << report;
  return m.empty() ? -1.0 : std::stod(m[1]);
}

TEST(DdsDeployment, ControlNodeFollowsThePerceptionNodeReturnsToRestWhenItDiesAndResumes) {
  ASSERT_TRUE(std::filesystem::exists(testing::PointguardBinary()))
      << "build the pointguard binary first: " << testing::PointguardBinary();
  const pointguard::testing::ScratchDir scratch;
  GenerateOptions generate;
  generate.scenario = "static";  // target 0 (right hand) at (0.70, -0.14, 0.86) in B
  generate.out = scratch.path() / "dataset";
  generate.duration_s = 2.0;
  generate.rate_hz = 10.0;
  ASSERT_EQ(GenerateDataset(generate).frames, 20u);

  const std::uint32_t domain = testing::ClaimTestDomainId();
  const std::string domain_text = std::to_string(domain);
  Participant participant(domain, testing::LoopbackConfig());
  testing::StateWatch watch(participant);
  Child control({testing::PointguardBinary(), "control-node", "--duration", "60", "--domain", domain_text,
                 "--dds-config", testing::LoopbackXmlPath(), "--targets", "0:right,1:left", "--max-age", "0.8",
                 "--lost-target", "return_to_rest", "--model", testing::HumanoidModelPath()});
  ASSERT_TRUE(watch.PollUntil([&] { return watch.state_count() > 0; }, std::chrono::milliseconds(10000)))
      << "no joint states from the control node";
  EXPECT_EQ(watch.latest().joint_count, watch.num_joints()) << "every joint of the model is published";
  const Eigen::Vector3d p_rest = watch.RestHandTip(control::Hand::kRight);
  watch.PollFor(std::chrono::milliseconds(300));
  EXPECT_LT((watch.HandTip(watch.latest(), control::Hand::kRight) - p_rest).norm(), 1e-6)
      << "without targets the hand stays at rest";

  auto perception = [&] {
    return std::make_unique<Child>(std::vector<std::string>{
        testing::PointguardBinary(), "perception-node", "--dataset", generate.out.string(), "--loop", "--domain",
        domain_text, "--dds-config", testing::LoopbackXmlPath()});
  };
  auto first = perception();
  const std::uint64_t targets_before = watch.target_messages();
  ASSERT_TRUE(watch.PollUntil([&] { return watch.target_messages() >= targets_before + 10; },
                              std::chrono::milliseconds(15000)))
      << "no targets from the perception node";
  watch.PollFor(std::chrono::milliseconds(2500));
  const Eigen::Vector3d p_following = watch.HandTip(watch.latest(), control::Hand::kRight);
  const double moved = (p_following - p_rest).norm();
  EXPECT_GT(moved, 0.05) << "the right hand follows the dataset's target 0";

  first->Kill();  // perception dies: SIGKILL, by its PID
  watch.PollFor(std::chrono::milliseconds(300));
  const std::uint64_t targets_at_death = watch.target_messages();
  const std::uint64_t states_at_death = watch.state_count();
  watch.PollFor(std::chrono::milliseconds(4000));  // stale after 0.8 s, then back to rest
  EXPECT_EQ(watch.target_messages(), targets_at_death) << "no targets once perception is dead";
  EXPECT_GT(watch.state_count(), states_at_death + 400) << "the state keeps flowing at 200 Hz";
  const Eigen::Vector3d p_lost = watch.HandTip(watch.latest(), control::Hand::kRight);
  EXPECT_LT((p_lost - p_rest).norm(), 0.25 * moved)
      << "the targets are stale: the hand returns to rest (rest " << p_rest.transpose() << ", now "
      << p_lost.transpose() << ")";

  auto second = perception();  // perception is back
  ASSERT_TRUE(watch.PollUntil([&] { return watch.target_messages() >= targets_at_death + 10; },
                              std::chrono::milliseconds(15000)))
      << "no targets from the second perception node";
  watch.PollFor(std::chrono::milliseconds(2500));
  const Eigen::Vector3d p_resumed = watch.HandTip(watch.latest(), control::Hand::kRight);
  EXPECT_GT((p_resumed - p_rest).norm(), 0.5 * moved) << "the hand follows the target again";
  second->Kill();
  EXPECT_GT(watch.min_distance(), 0.0) << "no self-collision at any tick";
  EXPECT_GT(watch.collision_count(), 0u);

  control.Stop();
  std::string report;
  ASSERT_EQ(control.Finish(std::chrono::seconds(20), &report), 0) << report;
  EXPECT_GE(Number(report, "lost_events"), 1) << report;
  EXPECT_GE(Number(report, "resumed_events"), 1) << report;
  EXPECT_EQ(Number(report, "invalid_steps"), 0) << report;
  EXPECT_GT(Number(report, "min_distance"), 0.0) << report;
  std::smatch targets;
  ASSERT_TRUE(std::regex_search(report, targets, std::regex("targets accepted=([0-9]+) rejected=([0-9]+)"))) << report;
  EXPECT_GE(std::stoi(targets[1]), 20) << report;
}

}  // namespace
}  // namespace pointguard::app::dds
