// What a ROS 2 node sees through DDS discovery: the ROS 2 topic and type names.
#include <gtest/gtest.h>

#include <map>
#include <string>

#include <dds/dds.h>

#include "dds_test_support.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/dds/topics.h"

namespace pointguard::app::dds {
namespace {

// topic name -> type name of every publication on the built-in DCPSPublication topic.
std::map<std::string, std::string> DiscoveredPublications(dds_entity_t reader) {
  std::map<std::string, std::string> found;
  void* samples[32] = {nullptr};
  dds_sample_info_t infos[32];
  const dds_return_t n = dds_read(reader, samples, infos, 32, 32);
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos[i].valid_data) continue;
    const auto* endpoint = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    found[endpoint->topic_name] = endpoint->type_name;
  }
  if (n > 0) dds_return_loan(reader, samples, n);
  return found;
}

TEST(DdsDiscovery, PublicationsCarryTheRos2TopicAndTypeNames) {
  Participant participant(testing::ClaimTestDomainId(), testing::LoopbackConfig());
  StatePublisher publisher(participant, {{"j0"}, {"a"}, 8});
  const dds_entity_t reader =
      dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  ASSERT_GT(reader, 0) << dds_strretcode(reader);

  const std::map<std::string, std::string> expected = {
      {std::string(kJointStatesTopic), "sensor_msgs::msg::dds_::JointState_"},
      {std::string(kTargetsTopic), "pointguard_msgs::msg::dds_::Targets_"},
      {std::string(kCollisionTopic), "pointguard_msgs::msg::dds_::CollisionStatus_"},
      {std::string(kTargetRightTopic), "geometry_msgs::msg::dds_::PointStamped_"},
      {std::string(kTargetLeftTopic), "geometry_msgs::msg::dds_::PointStamped_"},
  };
  std::map<std::string, std::string> found;
  testing::WaitFor([&] {
    found = DiscoveredPublications(reader);
    return found.size() >= expected.size();
  });
  ASSERT_EQ(found.count("rt/joint_states"), 1u) << "no publication of rt/joint_states";
  EXPECT_EQ(found.at("rt/joint_states"), "sensor_msgs::msg::dds_::JointState_");
  for (const auto& [topic, type] : expected) {
    ASSERT_EQ(found.count(topic), 1u) << "no publication of " << topic;
    EXPECT_EQ(found.at(topic), type) << topic;
  }
  EXPECT_EQ(kJointStateType, found.at("rt/joint_states"));
  EXPECT_EQ(kTargetsType, found.at(std::string(kTargetsTopic)));
}

}  // namespace
}  // namespace pointguard::app::dds
