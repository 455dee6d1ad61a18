// WriterWatch: the writers of a topic in other participants (a second control-node on one
// domain interleaved two robots on rt/joint_states without a word).
#include <gtest/gtest.h>

#include <optional>

#include "dds_test_support.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/app/dds/writer_watch.h"

namespace pointguard::app::dds {
namespace {

using testing::ClaimTestDomainId;
using testing::LoopbackConfig;
using testing::WaitFor;

TEST(DdsWriterWatch, SeesAnotherParticipantsWriterButNotItsOwn) {
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  WriterWatch own_view(participant, std::string(kJointStatesTopic));
  std::optional<Writer<JointStateSample>> writer;
  writer.emplace(participant, kJointStatesTopic, std::vector<std::string>{"a"});
  Writer<PointStampedSample> other_topic(participant, kTargetRightTopic);
  const dds_entity_t second = dds_create_participant(participant.domain_id(), nullptr, nullptr);
  ASSERT_GT(second, 0);
  {
    WriterWatch second_view(second, std::string(kJointStatesTopic));
    EXPECT_TRUE(WaitFor([&] { return second_view.OtherWriters() == 1; }))
        << "the first participant's rt/joint_states writer, and not its target writer";
    EXPECT_EQ(own_view.OtherWriters(), 0u) << "a participant's own writer is not another writer";
    writer.reset();
    EXPECT_TRUE(WaitFor([&] { return second_view.OtherWriters() == 0; })) << "a deleted writer is gone";
  }
  dds_delete(second);
}

}  // namespace
}  // namespace pointguard::app::dds
