// In-process publish and subscribe of every message type, on loopback.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dds_test_support.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/dds/topics.h"

namespace pointguard::app::dds {
namespace {

using testing::ClaimTestDomainId;
using testing::LoopbackConfig;
using testing::WaitFor;

// Writes `sent` once both ends matched and returns what the reader took.
template <typename Sample>
std::vector<Sample> RoundTrip(std::string_view topic, const std::vector<Sample>& sent,
                              std::vector<std::string> names = {},
                              std::vector<std::string>* received_names = nullptr) {
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  Reader<Sample> reader(participant, topic);
  Writer<Sample> writer(participant, topic, std::move(names));
  EXPECT_TRUE(WaitFor([&] { return writer.MatchedReaders() == 1; })) << "reader never matched";
  for (const Sample& sample : sent) EXPECT_TRUE(writer.Write(sample));
  std::vector<Sample> received;
  WaitFor([&] {
    reader.Take(&received);
    return received.size() >= sent.size();
  });
  EXPECT_EQ(reader.malformed(), 0u);
  if (received_names != nullptr) *received_names = reader.names();
  return received;
}

TEST(DdsRoundTrip, JointStateKeepsNamesPositionsVelocitiesAndStamp) {
  const std::vector<std::string> names = {"r_shoulder_pitch", "r_shoulder_roll", "r_elbow"};
  std::vector<JointStateSample> sent(3);
  for (std::size_t k = 0; k < sent.size(); ++k) {
    sent[k].stamp_ns = 1'700'000'000'123'456'789 + static_cast<std::int64_t>(k) * 5'000'000;
    sent[k].joint_count = 3;
    for (std::size_t i = 0; i < 3; ++i) {
      sent[k].position[i] = 0.1 * static_cast<double>(k) - 0.5 * static_cast<double>(i);
      sent[k].velocity[i] = -1.25 + static_cast<double>(i + k);
    }
  }
  std::vector<std::string> received_names;
  const auto received = RoundTrip(kJointStatesTopic, sent, names, &received_names);
  ASSERT_EQ(received.size(), sent.size());
  EXPECT_EQ(received_names, names);
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(received[k].stamp_ns, sent[k].stamp_ns) << "sample " << k;
    ASSERT_EQ(received[k].joint_count, 3u);
    for (std::size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(received[k].position[i], sent[k].position[i]);
      EXPECT_EQ(received[k].velocity[i], sent[k].velocity[i]);
    }
  }
}

TEST(DdsRoundTrip, JointStateWithTheWrongJointCountIsRefusedBeforeTheWire) {
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  Writer<JointStateSample> writer(participant, kJointStatesTopic, {"a", "b"});
  JointStateSample sample;
  sample.joint_count = 3;
  EXPECT_FALSE(writer.Write(sample));
  EXPECT_EQ(writer.errors(), 1u);
}

TEST(DdsRoundTrip, PointStampedKeepsThePointAndNegativeStamps) {
  const std::vector<PointStampedSample> sent = {{-1'500'000'001, {0.3, -0.2, 1.1}},
                                                {42, {1e-9, 2.5, -0.75}}};
  const auto received = RoundTrip(kTargetRightTopic, sent);
  ASSERT_EQ(received.size(), sent.size());
  for (std::size_t k = 0; k < sent.size(); ++k) {
    EXPECT_EQ(received[k].stamp_ns, sent[k].stamp_ns);
    EXPECT_EQ(received[k].p_BT, sent[k].p_BT);
  }
}

TEST(DdsRoundTrip, TargetsKeepEveryField) {
  TargetsSample sample;
  sample.stamp_ns = 1'700'000'000'000'000'000;
  sample.count = 2;
  sample.targets[0] = {7, Hand::kRight, {0.4, -0.2, 0.9}, {0.01, 0.0, -0.02}, true, 0.0,
                       sample.stamp_ns - 3'000'000};
  sample.targets[1] = {11, Hand::kLeft, {0.5, 0.3, 1.0}, {0.0, 0.1, 0.0}, false, 0.35,
                       sample.stamp_ns - 350'000'000};
  const auto received = RoundTrip(kTargetsTopic, std::vector<TargetsSample>{sample});
  ASSERT_EQ(received.size(), 1u);
  const TargetsSample& got = received[0];
  EXPECT_EQ(got.stamp_ns, sample.stamp_ns);
  ASSERT_EQ(got.count, 2u);
  for (std::uint32_t i = 0; i < 2; ++i) {
    EXPECT_EQ(got.targets[i].id, sample.targets[i].id);
    EXPECT_EQ(got.targets[i].hand, sample.targets[i].hand);
    EXPECT_EQ(got.targets[i].p_BT, sample.targets[i].p_BT);
    EXPECT_EQ(got.targets[i].v_BT, sample.targets[i].v_BT);
    EXPECT_EQ(got.targets[i].visible, sample.targets[i].visible);
    EXPECT_EQ(got.targets[i].stale_age, sample.targets[i].stale_age);
    EXPECT_EQ(got.targets[i].stamp_ns, sample.targets[i].stamp_ns);
  }
}

TEST(DdsRoundTrip, CollisionStatusKeepsPairsByNameWitnessesAndZone) {
  const std::vector<std::string> segments = {"head", "chest", "r_forearm", "l_hand"};
  CollisionStatusSample sample;
  sample.stamp_ns = 123'456'789;
  sample.closest = {2, 3, 0.021};
  sample.blending = (0.04 - 0.021) / 0.03;
  sample.virtual_force = 0.019 * 50.0;
  sample.zone = Zone::kYellow;
  sample.p_B1 = {0.3, -0.05, 0.8};
  sample.p_B2 = {0.3, -0.029, 0.8};
  sample.yellow_count = 2;
  sample.yellow_pairs[0] = {2, 3, 0.021};
  sample.yellow_pairs[1] = {2, 1, 0.035};
  std::vector<std::string> learned;
  const auto received =
      RoundTrip(kCollisionTopic, std::vector<CollisionStatusSample>{sample}, segments, &learned);
  ASSERT_EQ(received.size(), 1u);
  const CollisionStatusSample& got = received[0];
  auto name = [&](std::uint16_t index) { return learned.at(index); };
  EXPECT_EQ(name(got.closest.segment_a), "r_forearm");
  EXPECT_EQ(name(got.closest.segment_b), "l_hand");
  EXPECT_EQ(got.closest.distance, 0.021);
  EXPECT_EQ(got.blending, sample.blending);
  EXPECT_EQ(got.virtual_force, sample.virtual_force);
  EXPECT_EQ(got.zone, Zone::kYellow);
  EXPECT_EQ(got.p_B1, sample.p_B1);
  EXPECT_EQ(got.p_B2, sample.p_B2);
  ASSERT_EQ(got.yellow_count, 2u);
  EXPECT_EQ(name(got.yellow_pairs[1].segment_a), "r_forearm");
  EXPECT_EQ(name(got.yellow_pairs[1].segment_b), "chest");
  EXPECT_EQ(got.yellow_pairs[1].distance, 0.035);
}

TEST(DdsRoundTrip, CommandKeepsEveryField) {
  CommandSample attach;
  attach.stamp_ns = 99;
  attach.kind = CommandKind::kAttachObject;
  attach.hand = Hand::kLeft;
  attach.object_radius = 0.03;
  attach.object_length = 0.25;
  CommandSample manual;
  manual.kind = CommandKind::kSetManualTarget;
  manual.p_BT = {0.45, -0.1, 0.95};
  manual.avoidance_mode = AvoidanceMode::kTaskQp;
  const auto received = RoundTrip(kCommandTopic, std::vector<CommandSample>{attach, manual});
  ASSERT_EQ(received.size(), 2u);
  EXPECT_EQ(received[0].stamp_ns, 99);
  EXPECT_EQ(received[0].kind, CommandKind::kAttachObject);
  EXPECT_EQ(received[0].hand, Hand::kLeft);
  EXPECT_EQ(received[0].object_radius, 0.03);
  EXPECT_EQ(received[0].object_length, 0.25);
  EXPECT_EQ(received[1].kind, CommandKind::kSetManualTarget);
  EXPECT_EQ(received[1].p_BT, manual.p_BT);
  EXPECT_EQ(received[1].avoidance_mode, AvoidanceMode::kTaskQp);
}

TEST(DdsStatePublisher, EveryPushedSampleReachesItsTopicAndEachHandGetsItsPoint) {
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  Reader<JointStateSample> joint_states(participant, kJointStatesTopic);
  Reader<CollisionStatusSample> collision(participant, kCollisionTopic);
  Reader<TargetsSample> targets(participant, kTargetsTopic);
  Reader<PointStampedSample> right(participant, kTargetRightTopic);
  Reader<PointStampedSample> left(participant, kTargetLeftTopic);
  StatePublisher publisher(participant, {{"j0", "j1"}, {"a", "b"}, 64});
  ASSERT_TRUE(WaitFor([&] {
    return publisher.MatchedJointStateReaders() == 1 && left.MatchedWriters() == 1 &&
           collision.MatchedWriters() == 1;
  }));

  constexpr int kTicks = 20;  // < keep-last 10 per read below: the reader drains as it goes
  std::vector<JointStateSample> got_states;
  std::vector<CollisionStatusSample> got_collision;
  for (int tick = 0; tick < kTicks; ++tick) {
    JointStateSample state;
    state.stamp_ns = tick;
    state.joint_count = 2;
    state.position[0] = tick;
    state.position[1] = -tick;
    ASSERT_TRUE(publisher.PushJointState(state));
    CollisionStatusSample status;
    status.stamp_ns = tick;
    status.closest = {0, 1, 0.1 + tick};
    ASSERT_TRUE(publisher.PushCollisionStatus(status));
    ASSERT_TRUE(publisher.Flush(1'000'000'000));
    WaitFor([&] {
      joint_states.Take(&got_states);
      collision.Take(&got_collision);
      return got_states.size() == static_cast<std::size_t>(tick + 1) &&
             got_collision.size() == static_cast<std::size_t>(tick + 1);
    });
  }
  TargetsSample frame;
  frame.stamp_ns = 1000;
  frame.count = 2;
  frame.targets[0] = {3, Hand::kLeft, {0.1, 0.2, 0.3}, Eigen::Vector3d::Zero(), true, 0.0, 900};
  frame.targets[1] = {4, Hand::kRight, {0.4, 0.5, 0.6}, Eigen::Vector3d::Zero(), true, 0.0, 950};
  ASSERT_TRUE(publisher.PushTargets(frame));
  ASSERT_TRUE(publisher.Flush(1'000'000'000));

  std::vector<TargetsSample> got_targets;
  std::vector<PointStampedSample> got_right;
  std::vector<PointStampedSample> got_left;
  ASSERT_TRUE(WaitFor([&] {
    targets.Take(&got_targets);
    right.Take(&got_right);
    left.Take(&got_left);
    return !got_targets.empty() && !got_right.empty() && !got_left.empty();
  }));
  ASSERT_EQ(got_states.size(), static_cast<std::size_t>(kTicks));
  for (int tick = 0; tick < kTicks; ++tick) {
    EXPECT_EQ(got_states[static_cast<std::size_t>(tick)].position[1], -tick) << "in order";
    EXPECT_EQ(got_collision[static_cast<std::size_t>(tick)].closest.distance, 0.1 + tick);
  }
  EXPECT_EQ(got_targets[0].count, 2u);
  EXPECT_EQ(got_right[0].p_BT, frame.targets[1].p_BT) << "right hand: target 4";
  EXPECT_EQ(got_right[0].stamp_ns, 950);
  EXPECT_EQ(got_left[0].p_BT, frame.targets[0].p_BT) << "left hand: target 3";
  const StatePublisherStats stats = publisher.stats();
  EXPECT_EQ(stats.joint_states_written, static_cast<std::uint64_t>(kTicks));
  EXPECT_EQ(stats.points_written, 2u);
  EXPECT_EQ(stats.dropped, 0u);
  EXPECT_EQ(stats.write_errors, 0u);
}

TEST(DdsStatePublisher, AFullQueueDropsAndCountsInsteadOfBlocking) {
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  StatePublisher publisher(participant, {{"j0"}, {}, 1});
  JointStateSample state;
  state.joint_count = 1;
  // The thread drains concurrently, so a burst may or may not overflow a 1-slot queue;
  // what must hold is that every push returns and pushed = written + dropped.
  std::uint64_t accepted = 0;
  for (int i = 0; i < 1000; ++i) accepted += publisher.PushJointState(state) ? 1 : 0;
  ASSERT_TRUE(publisher.Flush(2'000'000'000));
  const StatePublisherStats stats = publisher.stats();
  EXPECT_EQ(stats.joint_states_written, accepted);
  EXPECT_EQ(stats.dropped, 1000 - accepted);
}

}  // namespace
}  // namespace pointguard::app::dds
