// The control node's lost-target policies, on loopback: this test publishes a right-hand
// target to a `pointguard control-node` child, stops, and watches over DDS what the hand
// does once the target is stale: hold_last keeps it at the target, return_to_rest brings
// it back to its rest posture. Both resume when targets come back (dds_deployment_test).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <regex>
#include <string>
#include <thread>

#include "dds_state_watch.h"
#include "dds_test_support.h"
#include "pointguard/app/dds/state_publisher.h"

namespace pointguard::app::dds {
namespace {

using testing::Child;

const Eigen::Vector3d kTarget_B(0.35, -0.20, 0.95);  // [m] right hand, within reach

struct LostTargetRun {
  Eigen::Vector3d p_following;  // [m] right hand tip after 3 s of fresh targets
  Eigen::Vector3d p_after;      // [m] ... and 3 s after the last one
  Eigen::Vector3d p_rest;       // [m] at the model's rest configuration
  double min_distance = 0.0;    // [m] over every published collision status
  std::string report;           // the node's final report
  int exit_code = -1;
};

LostTargetRun RunWithPolicy(const std::string& policy) {
  LostTargetRun run;
  const std::uint32_t domain = testing::ClaimTestDomainId();
  Participant participant(domain, testing::LoopbackConfig());
  testing::StateWatch watch(participant);
  StatePublisherConfig config;
  config.publish_robot_state = false;
  StatePublisher publisher(participant, config);
  Child control({testing::PointguardBinary(), "control-node", "--duration", "30", "--domain", std::to_string(domain),
                 "--dds-config", testing::LoopbackXmlPath(), "--targets", "0:right", "--max-age", "0.3",
                 "--lost-target", policy, "--model", testing::HumanoidModelPath()});
  EXPECT_TRUE(watch.PollUntil([&] { return watch.state_count() > 0; }, std::chrono::milliseconds(10000)))
      << "no joint states from the control node";
  EXPECT_TRUE(testing::WaitFor([&] { return publisher.MatchedTargetsReaders() > 0; }))
      << "the control node's targets reader was never discovered";
  run.p_rest = watch.RestHandTip(control::Hand::kRight);

  for (int frame = 0; frame < 31; ++frame) {  // 3 s at 10 Hz, after one hostile frame
    TargetsSample targets;
    targets.stamp_ns = WallClockNs();
    targets.count = 1;
    targets.targets[0] = {0, Hand::kRight, kTarget_B, Eigen::Vector3d::Zero(), true, 0.0, targets.stamp_ns};
    if (frame == 0) targets.targets[0].p_BT.y() = std::nan("");  // the node's gate must reject it
    publisher.PushTargets(targets);
    watch.PollFor(std::chrono::milliseconds(100));
  }
  run.p_following = watch.HandTip(watch.latest(), control::Hand::kRight);
  watch.PollFor(std::chrono::milliseconds(3000));  // the target is stale after 0.3 s
  run.p_after = watch.HandTip(watch.latest(), control::Hand::kRight);
  run.min_distance = watch.min_distance();
  control.Stop();
  run.exit_code = control.Finish(std::chrono::seconds(20), &run.report);
  return run;
}

int Count(const std::string& report, const std::string& key) {
  std::smatch m;
  return std::regex_search(report, m, std::regex(key + "=([0-9]+)")) ? std::stoi(m[1]) : -1;
}

TEST(DdsLostTarget, HoldLastKeepsTheHandAtItsLastTarget) {
  const LostTargetRun run = RunWithPolicy("hold_last");
  ASSERT_EQ(run.exit_code, 0) << run.report;
  const double moved = (run.p_following - run.p_rest).norm();
  ASSERT_GT(moved, 0.05) << "the hand must have left its rest posture towards the target";
  EXPECT_LE((run.p_after - kTarget_B).norm(), (run.p_following - kTarget_B).norm() + 0.01)
      << "hold_last: the hand must stay at (or keep closing on) the last target, not move away";
  EXPECT_GT((run.p_after - run.p_rest).norm(), 0.8 * moved) << "hold_last must not return to rest";
  EXPECT_EQ(Count(run.report, "lost_events"), 1) << run.report;
  EXPECT_NE(run.report.find("lost_policy=hold_last"), std::string::npos) << run.report;
  EXPECT_EQ(Count(run.report, "non_finite"), 1) << "the NaN target is rejected and counted: " << run.report;
  EXPECT_GT(run.min_distance, 0.0) << "no self-collision at any tick";
}

TEST(DdsLostTarget, ReturnToRestBringsTheHandBackToItsRestPosture) {
  const LostTargetRun run = RunWithPolicy("return_to_rest");
  ASSERT_EQ(run.exit_code, 0) << run.report;
  const double moved = (run.p_following - run.p_rest).norm();
  ASSERT_GT(moved, 0.05) << "the hand must have left its rest posture towards the target";
  EXPECT_LT((run.p_after - run.p_rest).norm(), 0.25 * moved)
      << "return_to_rest: 3 s after the target went stale the hand must be back near its rest posture "
      << "(rest " << run.p_rest.transpose() << ", after " << run.p_after.transpose() << ")";
  EXPECT_EQ(Count(run.report, "lost_events"), 1) << run.report;
  EXPECT_NE(run.report.find("lost_policy=return_to_rest"), std::string::npos) << run.report;
  EXPECT_EQ(Count(run.report, "non_finite"), 1) << "the NaN target is rejected and counted: " << run.report;
  EXPECT_GT(run.min_distance, 0.0) << "no self-collision at any tick";
}

}  // namespace
}  // namespace pointguard::app::dds
