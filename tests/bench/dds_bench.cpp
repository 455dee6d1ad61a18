// DDS bridge benchmarks, on loopback only (the shipped configuration):
//   - the cost of a publish in the control thread (a push into the SPSC queue), goal p99 <= 2 us,
//     with the publisher thread polling (default) and woken by each push;
//   - delivery over 10 s at 200 Hz to a subscriber in another process, goal >= 99.5 %;
//   - the one-way latency median (stamp before the push -> take in the other process),
//     beside ddsperf's ping/pong figure (round trip / 2) measured in the same run;
//   - the 200 Hz control loop (the humanoid's controller on the simulated robot, as control-node
//     runs it) with the visualisation topics off and on, side by side: deadline misses, the
//     tick's work (step + pushes) and the visualisation push alone, and the rates of rt/tf and
//     rt/pointguard/markers seen by a subscriber in another process.
// The subscriber is this binary re-executed with --subscriber-child, so no process forks
// with Cyclone DDS threads running.
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/dds/controller_samples.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/app/dds/visualization_publisher.h"
#include "pointguard/app/runtime/periodic_thread.h"
#include "pointguard/control/controller.h"
#include "pointguard/robot_sim/kinematic_sim.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace {

using namespace pointguard::app::dds;
using Clock = std::chrono::steady_clock;

const std::string kLoopbackXml = std::string(POINTGUARD_SOURCE_DIR) + "/app/dds/cyclonedds-loopback.xml";
std::string g_self;  // argv[0]

// A domain id of our own (same scheme as the tests: an flock per id, held for life).
std::uint32_t ClaimDomainId() {
  static const std::uint32_t claimed = [] {
    for (std::uint32_t k = 0; k < 200; ++k) {
      const std::uint32_t id = 1 + (static_cast<std::uint32_t>(getpid()) + k) % 200;
      const std::string path = "/tmp/pointguard-dds-domain-" + std::to_string(id) + ".lock";
      const int fd = open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
      if (fd >= 0 && flock(fd, LOCK_EX | LOCK_NB) == 0) return id;
      if (fd >= 0) close(fd);
    }
    return 200u;
  }();
  return claimed;
}

double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(q * static_cast<double>(values.size() - 1))];
}

// A child process with its stdout on a pipe; killed by its PID if still running at the end.
struct Child {
  pid_t pid = -1;
  int out = -1;
  Child(std::vector<std::string> argv, const std::vector<std::string>& env = {}) {
    int fds[2];
    if (pipe2(fds, O_CLOEXEC) != 0) return;
    pid = fork();
    if (pid == 0) {
      dup2(fds[1], STDOUT_FILENO);
      dup2(fds[1], STDERR_FILENO);
      for (const auto& e : env) putenv(const_cast<char*>(e.c_str()));
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      execvp(args[0], args.data());
      _exit(127);
    }
    close(fds[1]);
    out = fds[0];
  }
  // All of stdout, waiting at most `timeout` for the child to exit.
  std::string Finish(std::chrono::seconds timeout) {
    std::string text;
    fcntl(out, F_SETFL, O_NONBLOCK);
    const auto deadline = Clock::now() + timeout;
    char buffer[4096];
    for (;;) {
      const ssize_t n = read(out, buffer, sizeof buffer);
      if (n > 0) text.append(buffer, static_cast<std::size_t>(n));
      if (n == 0 && waitpid(pid, nullptr, WNOHANG) == pid) {
        pid = -1;
        break;
      }
      if (Clock::now() >= deadline) break;
      if (n <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return text;
  }
  ~Child() {
    if (pid > 0) {
      kill(pid, SIGKILL);
      waitpid(pid, nullptr, 0);
    }
    if (out >= 0) close(out);
  }
};

// --subscriber-child DOMAIN COUNT SECONDS: takes rt/joint_states until COUNT samples or
// SECONDS passed, then prints "received=N median_ns=M p99_ns=P".
int RunSubscriberChild(std::uint32_t domain, std::size_t count, double seconds) {
  Participant participant(domain, ResolveDomainConfig(kLoopbackXml, nullptr));
  Reader<JointStateSample> reader(participant, kJointStatesTopic);
  std::vector<JointStateSample> taken;
  taken.reserve(count + 16);
  std::vector<double> latency_ns;
  latency_ns.reserve(count + 16);
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (latency_ns.size() < count && Clock::now() < deadline) {
    reader.WaitForData(DDS_MSECS(100));
    taken.clear();
    reader.Take(&taken);
    const std::int64_t now = WallClockNs();
    for (const auto& s : taken) latency_ns.push_back(static_cast<double>(now - s.stamp_ns));
  }
  std::printf("received=%zu median_ns=%.0f p99_ns=%.0f\n", latency_ns.size(),
              Quantile(latency_ns, 0.5), Quantile(latency_ns, 0.99));
  return 0;
}

JointStateSample MakeState(std::uint32_t joints) {
  JointStateSample state;
  state.joint_count = joints;
  for (std::uint32_t i = 0; i < joints; ++i) state.position[i] = 0.01 * i;
  return state;
}

std::vector<std::string> JointNames(std::uint32_t joints) {
  std::vector<std::string> names;
  for (std::uint32_t i = 0; i < joints; ++i) names.push_back("joint_" + std::to_string(i));
  return names;
}

constexpr std::uint32_t kJoints = 27;  // the order of a humanoid model's joint count

struct Summary {
  double polling_one_way_median_us = 0;
  double notify_one_way_median_us = 0;
  double ddsperf_one_way_median_us = 0;
} g_summary;

// 10 s at 200 Hz from a paced "control thread" to a subscriber in another process.
// Arg 1: the publisher thread polls every 1 ms (the default); arg 0: every push wakes it.
void BM_DdsDelivery200Hz(benchmark::State& state) {
  const std::uint32_t domain = ClaimDomainId();
  constexpr int kTicks = 2000;  // 10 s at 200 Hz
  const bool polling = state.range(0) == 1;
  Participant participant(domain, ResolveDomainConfig(kLoopbackXml, nullptr));
  StatePublisher publisher(participant, {JointNames(kJoints), {}, 64, polling ? 1'000'000 : 0});
  Child subscriber({g_self, "--subscriber-child", std::to_string(domain), std::to_string(kTicks), "16"});
  const auto discovery_deadline = Clock::now() + std::chrono::seconds(5);
  while (publisher.MatchedJointStateReaders() == 0 && Clock::now() < discovery_deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (publisher.MatchedJointStateReaders() == 0) {
    state.SkipWithError("the subscriber process was not discovered within 5 s");
    return;
  }
  std::vector<double> cost_ns;
  cost_ns.reserve(kTicks);
  JointStateSample sample = MakeState(kJoints);
  for (auto _ : state) {
    auto next = Clock::now();
    for (int tick = 0; tick < kTicks; ++tick) {
      next += std::chrono::milliseconds(5);
      std::this_thread::sleep_until(next);
      sample.stamp_ns = WallClockNs();
      const auto t0 = Clock::now();
      publisher.PushJointState(sample);
      const auto t1 = Clock::now();
      cost_ns.push_back(std::chrono::duration<double, std::nano>(t1 - t0).count());
    }
  }
  publisher.Flush(2'000'000'000);
  const std::string report = subscriber.Finish(std::chrono::seconds(20));
  std::smatch m;
  if (!std::regex_search(report, m, std::regex("received=([0-9]+) median_ns=([0-9.]+) p99_ns=([0-9.]+)"))) {
    state.SkipWithError(("no report from the subscriber: " + report).c_str());
    return;
  }
  const double received = std::stod(m[1]);
  state.counters["push_median_ns"] = Quantile(cost_ns, 0.5);
  state.counters["push_p99_ns"] = Quantile(cost_ns, 0.99);
  state.counters["delivered_pct"] = 100.0 * received / kTicks;
  state.counters["one_way_median_us"] = std::stod(m[2]) * 1e-3;
  state.counters["one_way_p99_us"] = std::stod(m[3]) * 1e-3;
  state.counters["dropped"] = static_cast<double>(publisher.stats().dropped);
  (polling ? g_summary.polling_one_way_median_us : g_summary.notify_one_way_median_us) =
      std::stod(m[2]) * 1e-3;
}
BENCHMARK(BM_DdsDelivery200Hz)->ArgName("poll")->Arg(1)->Arg(0)->Iterations(1)->Unit(benchmark::kMillisecond);

// ddsperf (cyclonedds-tools) ping/pong at 200 Hz, same configuration, 5 s.
void BM_DdsperfPingPong200Hz(benchmark::State& state) {
  const std::string domain = std::to_string(ClaimDomainId());
  const std::vector<std::string> env = {"CYCLONEDDS_URI=file://" + kLoopbackXml};
  std::string ping_output;
  for (auto _ : state) {
    Child pong({"ddsperf", "-i", domain, "-D", "7", "pong"}, env);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    Child ping({"ddsperf", "-i", domain, "-D", "6", "ping", "200Hz"}, env);
    ping_output = ping.Finish(std::chrono::seconds(15));
    pong.Finish(std::chrono::seconds(5));
  }
  // Per-second lines: "... size 12 mean Xus min Yus 50% Zus 90% ...". The first second
  // includes discovery; the median of the other seconds' medians is the figure.
  std::vector<double> medians_us;
  const std::regex line("50% ([0-9.]+)us");
  bool first = true;
  for (auto it = std::sregex_iterator(ping_output.begin(), ping_output.end(), line);
       it != std::sregex_iterator(); ++it) {
    if (first) {
      first = false;
      continue;
    }
    medians_us.push_back(std::stod((*it)[1]));
  }
  if (medians_us.empty()) {
    state.SkipWithError(("no ddsperf latency in its output: " + ping_output.substr(0, 400)).c_str());
    return;
  }
  const double round_trip_us = Quantile(medians_us, 0.5);
  state.counters["round_trip_median_us"] = round_trip_us;
  state.counters["one_way_median_us"] = round_trip_us / 2.0;
  g_summary.ddsperf_one_way_median_us = round_trip_us / 2.0;
}
BENCHMARK(BM_DdsperfPingPong200Hz)->Iterations(1)->Unit(benchmark::kMillisecond);

// --viz-subscriber-child DOMAIN SECONDS: counts rt/tf and rt/pointguard/markers samples (and
// whether rt/robot_description arrived) for SECONDS, as RViz2 would subscribe, then prints
// "tf=N markers=M description=D".
int RunVisualizationSubscriberChild(std::uint32_t domain, double seconds) {
  Participant participant(domain, ResolveDomainConfig(kLoopbackXml, nullptr));
  auto reader = [&](const dds_topic_descriptor_t* descriptor, std::string_view topic, bool latched) {
    dds_qos_t* qos = CreateRos2Qos();
    if (latched) {
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    }
    const dds_entity_t t = dds_create_topic(participant.handle(), descriptor, std::string(topic).c_str(), qos, nullptr);
    const dds_entity_t r = dds_create_reader(participant.handle(), t, qos, nullptr);
    dds_delete_qos(qos);
    return r;
  };
  const dds_entity_t tf = reader(&tf2_msgs_msg_dds__TFMessage__desc, kTfTopic, false);
  const dds_entity_t markers = reader(&visualization_msgs_msg_dds__MarkerArray__desc, kMarkersTopic, false);
  const dds_entity_t description = reader(&std_msgs_msg_dds__String__desc, kRobotDescriptionTopic, true);
  std::size_t counts[3] = {0, 0, 0};
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    const dds_entity_t readers[3] = {tf, markers, description};
    for (int k = 0; k < 3; ++k) {
      void* loans[32] = {nullptr};
      dds_sample_info_t infos[32];
      const dds_return_t n = dds_take(readers[k], loans, infos, 32, 32);
      for (dds_return_t i = 0; i < n; ++i) counts[k] += infos[i].valid_data ? 1 : 0;
      if (n > 0) dds_return_loan(readers[k], loans, n);
    }
  }
  std::printf("tf=%zu markers=%zu description=%zu\n", counts[0], counts[1], counts[2]);
  // The type each writer announced, as a ROS 2 node discovers it.
  const dds_entity_t publications = dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  void* loans[64] = {nullptr};
  dds_sample_info_t infos[64];
  const dds_return_t n = dds_read(publications, loans, infos, 64, 64);
  for (dds_return_t i = 0; i < n; ++i) {
    const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(loans[i]);
    if (infos[i].valid_data) std::printf("writer %s %s\n", e->topic_name, e->type_name);
  }
  if (n > 0) dds_return_loan(publications, loans, n);
  return 0;
}

// The 200 Hz control loop as control-node runs it (PeriodicThread, SCHED_FIFO when permitted,
// the humanoid's controller stepping the simulated robot towards moving goals, JointState and
// CollisionStatus pushed every tick) for 10 s, with the visualisation publisher off (arg 0) or
// on (arg 1) and a subscriber process reading rt/tf and rt/pointguard/markers.
void BM_ControlLoopVisualization(benchmark::State& state) {
  const bool visualization = state.range(0) == 1;
  const std::uint32_t domain = ClaimDomainId();
  const pointguard::control::RobotModel model =
      pointguard::robot_sim::LoadRobotModel(pointguard::robot_sim::DefaultRobotModelPath());
  const auto config = pointguard::control::ControllerConfig::FromModel(model);
  pointguard::control::Controller controller(model, config);
  controller.SetGazeCapsulesEnabled(true);
  pointguard::robot_sim::KinematicSim sim(model, config.dt);
  sim.Reset(model.rest_configuration());
  Participant participant(domain, ResolveDomainConfig(kLoopbackXml, nullptr));
  StatePublisherConfig pc;
  pc.joint_names = pointguard::app::dds::JointNames(model);
  pc.segment_names = pointguard::app::dds::SegmentNames(controller.world());
  pc.publish_targets = false;
  StatePublisher publisher(participant, pc);
  const auto viz = visualization ? MakeVisualizationPublisher(participant, controller, pointguard::app::view::HeadCameraMount(model))
                                 : nullptr;
  constexpr int kTicks = 2000;  // 10 s
  Child subscriber({g_self, "--viz-subscriber-child", std::to_string(domain), "11.5"});
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // discovery
  std::vector<double> work_ns, viz_ns;
  work_ns.reserve(kTicks);
  viz_ns.reserve(kTicks);
  JointStateSample joint_state;
  CollisionStatusSample collision;
  auto visual = std::make_unique<VisualizationSample>();
  pointguard::app::LoopStats loop;
  for (auto _ : state) {
    pointguard::app::LoopOptions lo;
    lo.period_ns = 5'000'000;
    lo.max_ticks = kTicks;
    pointguard::app::PeriodicThread thread(lo, {}, [&](const pointguard::app::TickInfo& tick) {
      const auto t0 = Clock::now();
      const double t = 0.005 * static_cast<double>(tick.tick);
      controller.SetTarget(pointguard::control::Hand::kRight, {0.35, -0.05 + 0.15 * std::sin(0.8 * t), 0.9 + 0.1 * std::cos(0.8 * t)});
      controller.SetTarget(pointguard::control::Hand::kLeft, {0.35, 0.05 - 0.15 * std::sin(0.8 * t), 0.9 - 0.1 * std::cos(0.8 * t)});
      const auto& result = controller.Step(sim.q());
      sim.Integrate(result.qdot);
      const std::int64_t stamp = WallClockNs();
      pointguard::app::dds::FillJointState(sim.q(), sim.qdot(), stamp, &joint_state);
      publisher.PushJointState(joint_state);
      pointguard::app::dds::FillCollisionStatus(result, controller.kinematics().X_BW(), stamp, &collision);
      publisher.PushCollisionStatus(collision);
      const auto t1 = Clock::now();
      if (viz) {
        FillVisualization(controller, controller.kinematics().q(), stamp, {}, visual.get());
        viz->PushState(*visual);
      }
      const auto t2 = Clock::now();
      work_ns.push_back(std::chrono::duration<double, std::nano>(t2 - t0).count());
      if (viz) viz_ns.push_back(std::chrono::duration<double, std::nano>(t2 - t1).count());
      return true;
    });
    thread.Join();
    loop = thread.stats();
  }
  const std::string report = subscriber.Finish(std::chrono::seconds(20));
  std::smatch m;
  const bool counted = std::regex_search(report, m, std::regex("tf=([0-9]+) markers=([0-9]+) description=([0-9]+)"));
  state.counters["deadline_misses"] = static_cast<double>(loop.deadline_misses);
  state.counters["lateness_p99_us"] = 1e-3 * static_cast<double>(loop.lateness.p99_ns());
  state.counters["tick_work_median_us"] = 1e-3 * Quantile(work_ns, 0.5);
  state.counters["tick_work_p99_us"] = 1e-3 * Quantile(work_ns, 0.99);
  state.counters["viz_push_median_us"] = 1e-3 * Quantile(viz_ns, 0.5);
  state.counters["viz_push_p99_us"] = 1e-3 * Quantile(viz_ns, 0.99);
  if (counted) {
    state.counters["tf_hz"] = std::stod(m[1]) / 10.0;  // the loop's 10 s
    state.counters["markers_hz"] = std::stod(m[2]) / 10.0;
    state.counters["description"] = std::stod(m[3]);
  }
  if (viz) {
    const VisualizationStats st = viz->stats();
    state.counters["write_errors"] = static_cast<double>(st.write_errors);
  }
}
BENCHMARK(BM_ControlLoopVisualization)->ArgName("viz")->Arg(0)->Arg(1)->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  g_self = argv[0];
  if (argc == 5 && std::strcmp(argv[1], "--subscriber-child") == 0) {
    return RunSubscriberChild(static_cast<std::uint32_t>(std::stoul(argv[2])),
                              std::stoul(argv[3]), std::stod(argv[4]));
  }
  if (argc == 4 && std::strcmp(argv[1], "--viz-subscriber-child") == 0) {
    return RunVisualizationSubscriberChild(static_cast<std::uint32_t>(std::stoul(argv[2])), std::stod(argv[3]));
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\none-way latency median on loopback (stamp before the push -> take in another "
              "process):\n  bridge, polling publisher (default)  %8.1f us\n"
              "  bridge, woken on every push         %8.1f us\n"
              "  ddsperf ping/pong, round trip / 2   %8.1f us\n",
              g_summary.polling_one_way_median_us, g_summary.notify_one_way_median_us,
              g_summary.ddsperf_one_way_median_us);
  return 0;
}
