// The input gate: hostile or malformed Targets and Commands never reach a consumer.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "dds_test_support.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/input_subscriber.h"
#include "pointguard/app/dds/target_gate.h"
#include "pointguard/app/dds/topics.h"

namespace pointguard::app::dds {
namespace {

constexpr std::int64_t kNow = 1'700'000'000'000'000'000;  // [ns]
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TargetGateConfig TwoTargets() {
  TargetGateConfig config;
  config.targets = {{0, Hand::kRight}, {1, Hand::kLeft}};
  return config;
}

TargetSample Good(std::uint32_t id = 0, Hand hand = Hand::kRight) {
  return {id, hand, {0.4, -0.2, 0.9}, {0.0, 0.05, 0.0}, true, 0.0, kNow - 20'000'000};
}

TEST(TargetGate, AcceptsAPlausibleTarget) {
  const TargetGate gate(TwoTargets());
  EXPECT_EQ(gate.Check(Good(), kNow), Verdict::kAccepted);
  EXPECT_EQ(gate.Check(Good(1, Hand::kLeft), kNow), Verdict::kAccepted);
}

TEST(TargetGate, RejectsEachKindOfBadTargetWithItsReason) {
  const TargetGate gate(TwoTargets());
  struct Case {
    const char* what;
    TargetSample target;
    Verdict expected;
  };
  std::vector<Case> cases;
  auto with = [](auto edit) {
    TargetSample t = Good();
    edit(t);
    return t;
  };
  cases.push_back({"NaN x", with([](auto& t) { t.p_BT.x() = kNaN; }), Verdict::kNonFinite});
  cases.push_back({"+Inf z", with([](auto& t) { t.p_BT.z() = kInf; }), Verdict::kNonFinite});
  cases.push_back({"NaN velocity", with([](auto& t) { t.v_BT.y() = kNaN; }), Verdict::kNonFinite});
  cases.push_back({"-Inf age", with([](auto& t) { t.stale_age = -kInf; }), Verdict::kNonFinite});
  cases.push_back({"1 km away", with([](auto& t) { t.p_BT.x() = 1000.0; }), Verdict::kOutOfRange});
  cases.push_back({"below the floor", with([](auto& t) { t.p_BT.z() = -5.0; }), Verdict::kOutOfRange});
  cases.push_back({"supersonic", with([](auto& t) { t.v_BT.x() = 400.0; }), Verdict::kOutOfRange});
  cases.push_back({"negative age", with([](auto& t) { t.stale_age = -0.1; }), Verdict::kOutOfRange});
  cases.push_back({"unknown id", with([](auto& t) { t.id = 77; }), Verdict::kUnknownId});
  cases.push_back({"hand 7", with([](auto& t) { t.hand = static_cast<Hand>(7); }), Verdict::kWrongHand});
  cases.push_back({"id 0 on the left", with([](auto& t) { t.hand = Hand::kLeft; }), Verdict::kWrongHand});
  cases.push_back({"1 s old", with([](auto& t) { t.stamp_ns = kNow - 1'000'000'000; }), Verdict::kStale});
  cases.push_back({"epoch 0", with([](auto& t) { t.stamp_ns = 0; }), Verdict::kStale});
  cases.push_back({"1 s ahead", with([](auto& t) { t.stamp_ns = kNow + 1'000'000'000; }),
                   Verdict::kFromFuture});
  cases.push_back({"int64 max stamp",
                   with([](auto& t) { t.stamp_ns = std::numeric_limits<std::int64_t>::max(); }),
                   Verdict::kFromFuture});
  for (const Case& c : cases) {
    EXPECT_EQ(gate.Check(c.target, kNow), c.expected)
        << c.what << ": expected " << ToString(c.expected) << ", got "
        << ToString(gate.Check(c.target, kNow));
  }
}

TEST(TargetGate, EmptyTargetListAcceptsAnyIdButStillChecksTheHand) {
  const TargetGate gate{TargetGateConfig{}};
  TargetSample target = Good(12345, Hand::kLeft);
  EXPECT_EQ(gate.Check(target, kNow), Verdict::kAccepted);
  target.hand = static_cast<Hand>(2);
  EXPECT_EQ(gate.Check(target, kNow), Verdict::kWrongHand);
}

TEST(TargetGate, FilterKeepsOnlyAcceptedTargetsInOrderAndCountsTheRest) {
  TargetGate gate(TwoTargets());
  TargetsSample frame;
  frame.stamp_ns = kNow;
  frame.count = 5;
  frame.targets[0] = Good(0);
  frame.targets[1] = Good(77);  // unknown
  frame.targets[2] = Good(1, Hand::kLeft);
  frame.targets[3] = Good(0);   // duplicate
  frame.targets[4] = Good(1, Hand::kLeft);
  frame.targets[4].p_BT.y() = kNaN;
  EXPECT_EQ(gate.Filter(&frame, kNow), 2u);
  EXPECT_EQ(frame.count, 2u);
  EXPECT_EQ(frame.targets[0].id, 0u);
  EXPECT_EQ(frame.targets[1].id, 1u);
  const GateCounters& counters = gate.target_counters();
  EXPECT_EQ(counters.accepted(), 2u);
  EXPECT_EQ(counters.rejected(), 3u);
  EXPECT_EQ(counters.count(Verdict::kUnknownId), 1u);
  EXPECT_EQ(counters.count(Verdict::kDuplicateId), 1u);
  EXPECT_EQ(counters.count(Verdict::kNonFinite), 1u);
}

TEST(TargetGate, AStaleMessageRejectsAllItsTargets) {
  TargetGate gate(TwoTargets());
  TargetsSample frame;
  frame.stamp_ns = kNow - 2'000'000'000;
  frame.count = 2;
  frame.targets[0] = Good(0);
  frame.targets[1] = Good(1, Hand::kLeft);
  EXPECT_EQ(gate.Filter(&frame, kNow), 0u);
  EXPECT_EQ(gate.target_counters().count(Verdict::kStale), 2u);
}

TEST(TargetGate, RejectsBadCommands) {
  TargetGate gate(TwoTargets());
  auto command = [](CommandKind kind) {
    CommandSample c;
    c.stamp_ns = kNow;
    c.kind = kind;
    return c;
  };
  CommandSample attach = command(CommandKind::kAttachObject);
  attach.object_radius = 0.03;
  attach.object_length = 0.3;
  EXPECT_EQ(gate.Check(attach, kNow), Verdict::kAccepted);
  CommandSample manual = command(CommandKind::kSetManualTarget);
  manual.p_BT = {0.4, 0.0, 0.9};
  EXPECT_EQ(gate.Check(manual, kNow), Verdict::kAccepted);

  EXPECT_EQ(gate.Check(command(static_cast<CommandKind>(200)), kNow), Verdict::kUnknownKind);
  CommandSample mode = command(CommandKind::kSetAvoidanceMode);
  for (const AvoidanceMode known : {AvoidanceMode::kClosestPair, AvoidanceMode::kAllYellowPairs, AvoidanceMode::kTaskQp}) {
    mode.avoidance_mode = known;
    EXPECT_EQ(gate.Check(mode, kNow), Verdict::kAccepted) << static_cast<int>(known);
  }
  mode.avoidance_mode = static_cast<AvoidanceMode>(9);
  EXPECT_EQ(gate.Check(mode, kNow), Verdict::kUnknownKind);
  CommandSample huge = attach;
  huge.object_radius = 3.0;
  EXPECT_EQ(gate.Check(huge, kNow), Verdict::kOutOfRange);
  CommandSample nan_radius = attach;
  nan_radius.object_radius = kNaN;
  EXPECT_EQ(gate.Check(nan_radius, kNow), Verdict::kNonFinite);
  CommandSample far = manual;
  far.p_BT.z() = 1e6;
  EXPECT_EQ(gate.Check(far, kNow), Verdict::kOutOfRange);
  CommandSample inf_target = manual;
  inf_target.p_BT.x() = -kInf;
  EXPECT_EQ(gate.Check(inf_target, kNow), Verdict::kNonFinite);
  CommandSample no_hand = command(CommandKind::kDetachObject);
  no_hand.hand = static_cast<Hand>(3);
  EXPECT_EQ(gate.Check(no_hand, kNow), Verdict::kWrongHand);
  CommandSample old = command(CommandKind::kEnableOcclusionAvoidance);
  old.stamp_ns = kNow - 10'000'000'000;
  EXPECT_EQ(gate.Check(old, kNow), Verdict::kStale);

  EXPECT_TRUE(gate.Admit(attach, kNow));
  EXPECT_FALSE(gate.Admit(huge, kNow));
  EXPECT_EQ(gate.command_counters().accepted(), 1u);
  EXPECT_EQ(gate.command_counters().rejected(), 1u);
}

TEST(TargetGate, RefusesAnInconsistentConfiguration) {
  TargetGateConfig inverted;
  inverted.workspace_min_B = {1.0, 1.0, 1.0};
  inverted.workspace_max_B = {0.0, 0.0, 0.0};
  EXPECT_THROW(TargetGate{inverted}, std::invalid_argument);
  TargetGateConfig no_age;
  no_age.max_age = 0.0;
  EXPECT_THROW(TargetGate{no_age}, std::invalid_argument);
}

// Through DDS: a hostile writer floods the topics; the consumer sees only valid data and
// the subscriber's diagnostics count every rejection.
TEST(DdsInputSubscriber, HostileTargetsAndCommandsAreRejectedAndCounted) {
  Participant participant(testing::ClaimTestDomainId(), testing::LoopbackConfig());
  InputSubscriber input(participant, TwoTargets());
  Writer<TargetsSample> targets(participant, kTargetsTopic);
  Writer<CommandSample> commands(participant, kCommandTopic);
  ASSERT_TRUE(testing::WaitFor([&] { return targets.MatchedReaders() == 1 && commands.MatchedReaders() == 1; }));

  const std::int64_t now = WallClockNs();
  auto frame_of = [&](TargetSample target) {
    TargetsSample frame;
    frame.stamp_ns = now;
    frame.count = 1;
    frame.targets[0] = target;
    return frame;
  };
  TargetSample valid = Good(0);
  valid.stamp_ns = now;
  std::vector<TargetsSample> hostile;
  for (const double bad : {kNaN, kInf, -kInf, 1e9}) {
    TargetSample t = valid;
    t.p_BT.y() = bad;
    hostile.push_back(frame_of(t));
  }
  TargetSample unknown = valid;
  unknown.id = 999;
  hostile.push_back(frame_of(unknown));
  TargetSample stale = valid;
  stale.stamp_ns = now - 5'000'000'000;
  hostile.push_back(frame_of(stale));
  CommandSample bad_command;
  bad_command.stamp_ns = now;
  bad_command.kind = static_cast<CommandKind>(250);
  CommandSample good_command;
  good_command.stamp_ns = now;
  good_command.kind = CommandKind::kDisableOcclusionAvoidance;

  // Slowly enough that keep-last 10 never overwrites unread samples.
  for (const TargetsSample& frame : hostile) {
    ASSERT_TRUE(targets.Write(frame));
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(targets.Write(frame_of(valid)));
  ASSERT_TRUE(commands.Write(bad_command));
  ASSERT_TRUE(commands.Write(good_command));

  ASSERT_TRUE(testing::WaitFor([&] {
    const InputSubscriberStats stats = input.stats();
    return stats.targets.accepted() + stats.targets.rejected() == hostile.size() + 1 &&
           stats.commands.accepted() + stats.commands.rejected() == 2;
  })) << "the subscriber did not see every message";
  const InputSubscriberStats stats = input.stats();
  EXPECT_EQ(stats.targets.count(Verdict::kNonFinite), 3u);
  EXPECT_EQ(stats.targets.count(Verdict::kOutOfRange), 1u);
  EXPECT_EQ(stats.targets.count(Verdict::kUnknownId), 1u);
  EXPECT_EQ(stats.targets.count(Verdict::kStale), 1u);
  EXPECT_EQ(stats.targets.accepted(), 1u);
  EXPECT_EQ(stats.commands.count(Verdict::kUnknownKind), 1u);
  EXPECT_EQ(stats.commands.accepted(), 1u);

  TargetsSample popped;
  ASSERT_TRUE(input.TryPopTargets(&popped));
  ASSERT_EQ(popped.count, 1u);
  EXPECT_EQ(popped.targets[0].p_BT, valid.p_BT);
  EXPECT_FALSE(input.TryPopTargets(&popped)) << "only the valid frame reaches the consumer";
  CommandSample command;
  ASSERT_TRUE(input.TryPopCommand(&command));
  EXPECT_EQ(command.kind, CommandKind::kDisableOcclusionAvoidance);
  EXPECT_FALSE(input.TryPopCommand(&command));
}

}  // namespace
}  // namespace pointguard::app::dds
