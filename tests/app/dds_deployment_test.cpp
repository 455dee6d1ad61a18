// The two-process deployment on loopback: `pointguard control-node` in one process, a
// targets publisher in another (this test binary re-executed, publishing as the perception
// node does), and this test reading the state the control node publishes. Targets flow;
// the publisher is killed (SIGKILL, by its PID) and restarted; the control node holds, stays
// collision-free, and resumes.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "dds_test_support.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/dds/topics.h"

namespace pointguard::app::dds {
namespace {

constexpr const char* kStandInVariable = "POINTGUARD_DDS_TARGETS_STAND_IN";  // "DOMAIN X Y Z"

// A child process with stdout on a pipe; SIGKILLed by its PID unless it exited.
class Child {
 public:
  Child(std::vector<std::string> argv, const std::string& env = "") {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("pipe2 failed");
    pid_ = fork();
    if (pid_ == 0) {
      dup2(fds[1], STDOUT_FILENO);
      if (!env.empty()) putenv(const_cast<char*>(env.c_str()));
      std::vector<char*> args;
      for (auto& arg : argv) args.push_back(arg.data());
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    out_ = fds[0];
    fcntl(out_, F_SETFL, O_NONBLOCK);
  }
  ~Child() {
    Kill();
    close(out_);
  }
  void Kill() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  // Reads stdout to EOF and reaps, for at most `timeout`; the exit code, or -1 on timeout.
  int Finish(std::chrono::seconds timeout, std::string* output) {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    char buffer[4096];
    for (;;) {
      const ssize_t n = read(out_, buffer, sizeof buffer);
      if (n > 0) output->append(buffer, static_cast<std::size_t>(n));
      int status = 0;
      if (n == 0 && waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      if (std::chrono::steady_clock::now() >= deadline) return -1;
      if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }

 private:
  pid_t pid_ = -1;
  int out_ = -1;
};

// The targets publisher of the deployment, run only in a re-executed child (the variable
// is set): at 10 Hz for at most 30 s, target 0 (right hand) at X Y Z, preceded by one
// frame that the control node's gate must reject (NaN).
TEST(DdsDeploymentChild, PublishTargetsAsThePerceptionNodeDoes) {
  const char* spec = std::getenv(kStandInVariable);
  if (spec == nullptr) GTEST_SKIP() << "runs only as the child of DdsDeployment tests";
  std::istringstream in(spec);
  std::uint32_t domain = 0;
  Eigen::Vector3d p_BT;
  in >> domain >> p_BT.x() >> p_BT.y() >> p_BT.z();
  Participant participant(domain, testing::LoopbackConfig());
  StatePublisherConfig config;
  config.publish_robot_state = false;
  StatePublisher publisher(participant, config);
  testing::WaitFor([&] { return publisher.MatchedTargetsReaders() > 0; });
  for (int frame = 0; frame < 300; ++frame) {
    TargetsSample targets;
    targets.stamp_ns = WallClockNs();
    targets.count = 1;
    targets.targets[0] = {0, Hand::kRight, p_BT, Eigen::Vector3d::Zero(), true, 0.0, targets.stamp_ns};
    if (frame == 0) targets.targets[0].p_BT.y() = std::nan("");
    publisher.PushTargets(targets);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

// The latest joint state, and whether every collision status so far kept d > 0.
struct StateWatch {
  Reader<JointStateSample> states;
  Reader<CollisionStatusSample> collision;
  std::vector<JointStateSample> taken;
  std::vector<CollisionStatusSample> taken_collision;
  JointStateSample latest;
  std::uint64_t count = 0;
  double min_distance = 1e9;
  double max_speed = 0.0;  // largest |qdot_i| since the last ResetSpeed

  explicit StateWatch(const Participant& participant)
      : states(participant, kJointStatesTopic), collision(participant, kCollisionTopic) {}

  void Poll() {
    taken.clear();
    taken_collision.clear();
    states.Take(&taken);
    collision.Take(&taken_collision);
    for (const auto& s : taken) {
      latest = s;
      ++count;
      for (std::uint32_t i = 0; i < s.joint_count; ++i) max_speed = std::max(max_speed, std::abs(s.velocity[i]));
    }
    for (const auto& c : taken_collision) min_distance = std::min(min_distance, c.closest.distance);
  }
  void PollFor(std::chrono::milliseconds span) {
    const auto end = std::chrono::steady_clock::now() + span;
    while (std::chrono::steady_clock::now() < end) {
      states.WaitForData(DDS_MSECS(20));
      Poll();
    }
  }
};

double MaxDifference(const JointStateSample& a, const JointStateSample& b) {
  double largest = 0.0;
  for (std::uint32_t i = 0; i < std::min(a.joint_count, b.joint_count); ++i) {
    largest = std::max(largest, std::abs(a.position[i] - b.position[i]));
  }
  return largest;
}

TEST(DdsDeployment, ControlNodeFollowsTargetsHoldsWhenTheirPublisherDiesAndResumes) {
  const std::string binary = std::string(POINTGUARD_BINARY_DIR) + "/bin/pointguard";
  ASSERT_TRUE(std::filesystem::exists(binary)) << "build the pointguard binary first: " << binary;
  const std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
  const std::string loopback_xml = std::string(POINTGUARD_SOURCE_DIR) + "/app/dds/cyclonedds-loopback.xml";
  const std::uint32_t domain = testing::ClaimTestDomainId();
  const std::string domain_text = std::to_string(domain);

  Participant participant(domain, testing::LoopbackConfig());
  StateWatch watch(participant);
  Child control({binary, "control-node", "--duration", "14", "--domain", domain_text, "--dds-config",
                 loopback_xml, "--targets", "0:right,1:left", "--max-age", "0.3", "--model",
                 std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml"});
  ASSERT_TRUE(testing::WaitFor([&] {
    watch.Poll();
    return watch.count > 0;
  }, std::chrono::milliseconds(8000))) << "no joint states from the control node";
  const JointStateSample initial = watch.latest;
  EXPECT_GE(initial.joint_count, 20u) << "every joint of the model is published";
  watch.PollFor(std::chrono::milliseconds(500));
  EXPECT_LT(MaxDifference(watch.latest, initial), 1e-6) << "without targets it holds the initial posture";

  auto stand_in = [&](const char* p_BT) {
    return std::make_unique<Child>(
        std::vector<std::string>{self, "--gtest_filter=DdsDeploymentChild.*"},
        std::string(kStandInVariable) + "=" + domain_text + " " + p_BT);
  };
  auto first = stand_in("0.35 -0.20 0.95");
  watch.PollFor(std::chrono::milliseconds(3000));
  const JointStateSample following = watch.latest;
  EXPECT_GT(MaxDifference(following, initial), 0.02) << "the arm moves towards the target";

  first->Kill();  // perception dies
  const std::uint64_t before_hold = watch.count;
  watch.PollFor(std::chrono::milliseconds(1500));
  EXPECT_GT(watch.count, before_hold) << "the state keeps flowing while the targets are stale";
  const JointStateSample held = watch.latest;

  auto second = stand_in("0.25 -0.32 1.12");  // perception is back, the target moved
  watch.PollFor(std::chrono::milliseconds(3000));
  EXPECT_GT(MaxDifference(watch.latest, held), 0.02) << "the arm resumes towards the new target";
  second->Kill();
  EXPECT_GT(watch.min_distance, 0.0) << "no self-collision at any tick";

  std::string report;
  ASSERT_EQ(control.Finish(std::chrono::seconds(20), &report), 0) << report;
  auto number = [&](const std::string& key) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(report, m, std::regex(key + "=([0-9.]+)"))) << key << " in " << report;
    return m.empty() ? -1.0 : std::stod(m[1]);
  };
  EXPECT_GE(number("lost_events"), 1) << report;
  EXPECT_GE(number("resumed_events"), 1) << report;
  EXPECT_EQ(number("invalid_steps"), 0) << report;
  EXPECT_GT(number("min_distance"), 0.0) << report;
  std::smatch targets;
  ASSERT_TRUE(std::regex_search(report, targets, std::regex("targets accepted=([0-9]+) rejected=([0-9]+)[^\\n]* non_finite=([0-9]+)")))
      << report;
  EXPECT_GE(std::stoi(targets[1]), 10) << report;
  EXPECT_GE(std::stoi(targets[3]), 2) << "each publisher's NaN frame is rejected: " << report;
}

}  // namespace
}  // namespace pointguard::app::dds
