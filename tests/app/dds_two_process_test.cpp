// Two processes on loopback: this test publishes, a `pointguard monitor` child subscribes.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_support.h"
#include "pointguard/app/dds/state_publisher.h"

namespace pointguard::app::dds {
namespace {

using testing::Child;

TEST(DdsTwoProcess, MonitorInAnotherProcessReceivesJointStatesAndTargets) {
  const std::string binary = std::string(POINTGUARD_BINARY_DIR) + "/bin/pointguard";
  ASSERT_TRUE(std::filesystem::exists(binary)) << "build the pointguard binary first: " << binary;
  const std::uint32_t domain = testing::ClaimTestDomainId();
  Participant participant(domain, testing::LoopbackConfig());
  StatePublisher publisher(participant, {{"j0", "j1"}, {}, 64});

  Child monitor({binary, "monitor", "--duration", "4", "--interval", "1", "--topics",
                 "joint_states,targets", "--domain", std::to_string(domain), "--dds-config",
                 std::string(POINTGUARD_SOURCE_DIR) + "/app/dds/cyclonedds-loopback.xml"});
  ASSERT_TRUE(testing::WaitFor([&] { return publisher.MatchedJointStateReaders() == 1; },
                               std::chrono::milliseconds(4000)))
      << "the monitor's reader was never discovered";

  constexpr int kTicks = 200;  // 1 s at 200 Hz, targets at 10 Hz
  auto next = std::chrono::steady_clock::now();
  for (int tick = 0; tick < kTicks; ++tick) {
    JointStateSample state;
    state.stamp_ns = WallClockNs();
    state.joint_count = 2;
    state.position[0] = tick;
    state.position[1] = 0.5;
    publisher.PushJointState(state);
    if (tick % 20 == 0) {
      TargetsSample targets;
      targets.stamp_ns = state.stamp_ns;
      targets.count = 1;
      targets.targets[0].id = 5;
      targets.targets[0].p_BT = {0.4, -0.1, 0.9};
      targets.targets[0].visible = true;
      publisher.PushTargets(targets);
    }
    next += std::chrono::milliseconds(5);
    std::this_thread::sleep_until(next);
  }
  ASSERT_TRUE(publisher.Flush(1'000'000'000));

  std::string output;
  ASSERT_EQ(monitor.Finish(std::chrono::seconds(20), &output), 0) << output;
  std::smatch joint_states;
  ASSERT_TRUE(std::regex_search(output, joint_states,
                                std::regex("total rt/joint_states +samples=([0-9]+) +rate= *([0-9.]+) Hz +([^\\n]*)")))
      << output;
  const int received = std::stoi(joint_states[1]);
  // Reliable, keep-last 10: under heavy machine load a starved monitor may lose a few.
  EXPECT_GE(received, kTicks * 9 / 10) << output;
  EXPECT_LE(received, kTicks) << output;
  EXPECT_NE(joint_states[3].str().find("j0=199"), std::string::npos)
      << "the last joint state must be the last one published: " << output;
  std::smatch targets;
  ASSERT_TRUE(std::regex_search(output, targets, std::regex("total rt/pointguard/targets +samples=([0-9]+)[^\\n]*id 5 right")))
      << output;
  EXPECT_GE(std::stoi(targets[1]), 9) << output;
}

}  // namespace
}  // namespace pointguard::app::dds
