#pragma once
// Typed DDS writers and readers of the bridge's topics. Each Sample type (samples.h) maps
// to one ROS 2 message type:
//
//   JointStateSample      sensor_msgs/JointState           rt/joint_states
//   PointStampedSample    geometry_msgs/PointStamped       rt/pointguard/target_right|left
//   TargetsSample         pointguard_msgs/Targets          rt/pointguard/targets
//   CollisionStatusSample pointguard_msgs/CollisionStatus  rt/pointguard/collision
//   CommandSample         pointguard_msgs/Command          rt/pointguard/command
//
// with ROS 2's default QoS (topics.h). Neither class is thread-safe: one thread per object.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <dds/dds.h>

#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/samples.h"

namespace pointguard::app::dds {

// Encodes samples into their ROS 2 message and writes them. The message buffers are sized
// once in the constructor (array fields point straight into the sample) and the topic's
// single (keyless) instance is registered there, so a Write allocates nothing on
// pointguard's side and no instance is created per write when nobody subscribes.
template <typename Sample>
class Writer {
 public:
  // `names`: the joint names of a JointStateSample or the segment names a
  // CollisionStatusSample indexes; other types ignore them. Throws std::runtime_error
  // naming the topic on a DDS error or on more joints than JointStateSample::kCapacity.
  Writer(const Participant& participant, std::string_view topic,
         std::vector<std::string> names = {});
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // False, and counted in errors(), when the sample breaks its invariant (joint count,
  // segment index) or DDS refuses it. Never throws.
  bool Write(const Sample& sample);

  std::uint64_t errors() const;
  std::uint32_t MatchedReaders() const;
  dds_entity_t handle() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Takes and decodes what arrived on one topic. Decoding checks only the message's own
// consistency (array lengths, bounds); what the values mean is a gate's business.
template <typename Sample>
class Reader {
 public:
  // Throws std::runtime_error naming the topic on a DDS error.
  Reader(const Participant& participant, std::string_view topic);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // Appends every sample that arrived since the last call, oldest first, and returns how
  // many. Never blocks. Samples that do not decode are dropped and counted in malformed().
  std::size_t Take(std::vector<Sample>* out);

  // Waits at most `timeout_ns` for data to take; true when there is some.
  bool WaitForData(std::int64_t timeout_ns);

  // The names samples refer to by index: the joints of the latest JointState; every
  // segment a CollisionStatus has named so far. Empty for the other types.
  const std::vector<std::string>& names() const;

  std::uint64_t malformed() const;
  std::uint32_t MatchedWriters() const;
  dds_entity_t handle() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

extern template class Writer<JointStateSample>;
extern template class Writer<PointStampedSample>;
extern template class Writer<TargetsSample>;
extern template class Writer<CollisionStatusSample>;
extern template class Writer<CommandSample>;
extern template class Reader<JointStateSample>;
extern template class Reader<PointStampedSample>;
extern template class Reader<TargetsSample>;
extern template class Reader<CollisionStatusSample>;
extern template class Reader<CommandSample>;

// ROS 2's default QoS plus XCDR1, for a writer or reader made outside this header (tests,
// tools). The caller deletes it with dds_delete_qos.
dds_qos_t* CreateRos2Qos();

}  // namespace pointguard::app::dds
