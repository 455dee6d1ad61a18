#include "pointguard/app/dds/endpoints.h"

#include <algorithm>
#include <array>
#include <stdexcept>

#include "builtin_interfaces/msg/Time.h"
#include "geometry_msgs/msg/PointStamped.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/app/dds/wire_decode.h"
#include "pointguard_msgs/msg/CollisionStatus.h"
#include "pointguard_msgs/msg/Command.h"
#include "pointguard_msgs/msg/Targets.h"
#include "sensor_msgs/msg/JointState.h"

namespace pointguard::app::dds {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
// A CollisionStatus reader learns segment names as they arrive; past this many distinct
// names (a model has ~20) a sender is taken to be hostile and its samples malformed.
constexpr std::size_t kMaxLearnedNames = 256;

builtin_interfaces_msg_dds__Time_ ToTime(std::int64_t stamp_ns) {
  std::int64_t sec = stamp_ns / kNsPerS;
  std::int64_t nanosec = stamp_ns % kNsPerS;
  if (nanosec < 0) {  // floor division: nanosec stays in [0, 1e9)
    sec -= 1;
    nanosec += kNsPerS;
  }
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(nanosec)};
}

std::int64_t FromTime(const builtin_interfaces_msg_dds__Time_& time) {
  return std::int64_t{time.sec} * kNsPerS + std::int64_t{time.nanosec};
}

geometry_msgs_msg_dds__Point_ ToPoint(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
Eigen::Vector3d FromPoint(const geometry_msgs_msg_dds__Point_& p) { return {p.x, p.y, p.z}; }

// Cyclone's C messages hold non-const pointers but only read them on write.
char* Chars(const std::string& text) { return const_cast<char*>(text.c_str()); }

void SetHeader(std_msgs_msg_dds__Header_* header, std::int64_t stamp_ns,
               const std::string& frame_id) {
  header->stamp = ToTime(stamp_ns);
  header->frame_id = Chars(frame_id);
}

// Index of `name` in `names`, appending it when new; -1 past kMaxLearnedNames.
int Intern(const char* name, std::vector<std::string>* names) {
  const std::string_view view(name == nullptr ? "" : name);
  const auto found = std::find(names->begin(), names->end(), view);
  if (found != names->end()) return static_cast<int>(found - names->begin());
  if (names->size() >= kMaxLearnedNames) return -1;
  names->emplace_back(view);
  return static_cast<int>(names->size() - 1);
}

// Wire<Sample>: the message type and its encoder (buffers built once) and decoder.
template <typename Sample>
struct Wire;

template <>
struct Wire<JointStateSample> {
  using Message = sensor_msgs_msg_dds__JointState_;
  static const dds_topic_descriptor_t* Descriptor() { return &sensor_msgs_msg_dds__JointState__desc; }

  struct Encoder {
    std::string frame_id{kBaseFrameId};
    std::vector<std::string> names;
    std::vector<char*> name_pointers;
    std::vector<double> zeros;  // what the arrays point at until the first Encode
    Message message{};

    explicit Encoder(std::vector<std::string> joint_names) : names(std::move(joint_names)) {
      if (names.size() > JointStateSample::kCapacity) {
        throw std::runtime_error("JointState writer: " + std::to_string(names.size()) +
                                 " joints exceed the capacity of " +
                                 std::to_string(JointStateSample::kCapacity));
      }
      for (const auto& name : names) name_pointers.push_back(Chars(name));
      zeros.assign(names.size(), 0.0);
      const auto count = static_cast<std::uint32_t>(names.size());
      message.name = {count, count, name_pointers.data(), false};
      message.position = {count, count, zeros.data(), false};
      message.velocity = {count, count, zeros.data(), false};
      message.effort = {0, 0, nullptr, false};
      SetHeader(&message.header, 0, frame_id);
    }

    const Message* Encode(const JointStateSample& sample) {
      if (sample.joint_count != names.size()) return nullptr;
      message.header.stamp = ToTime(sample.stamp_ns);
      // Zero-copy: the arrays are only read during dds_write.
      message.position._buffer = const_cast<double*>(sample.position.data());
      message.velocity._buffer = const_cast<double*>(sample.velocity.data());
      return &message;
    }
  };

  static bool Decode(const Message& message, JointStateSample* sample,
                     std::vector<std::string>* names) {
    const std::uint32_t count = message.name._length;
    if (count > JointStateSample::kCapacity || message.position._length != count ||
        (message.velocity._length != count && message.velocity._length != 0)) {
      return false;
    }
    bool same_names = names->size() == count;
    for (std::uint32_t i = 0; same_names && i < count; ++i) {
      same_names = (*names)[i] == message.name._buffer[i];
    }
    if (!same_names) names->assign(message.name._buffer, message.name._buffer + count);
    sample->stamp_ns = FromTime(message.header.stamp);
    sample->joint_count = count;
    std::copy_n(message.position._buffer, count, sample->position.begin());
    if (message.velocity._length == count) {
      std::copy_n(message.velocity._buffer, count, sample->velocity.begin());
    } else {
      std::fill_n(sample->velocity.begin(), count, 0.0);
    }
    return true;
  }
};

template <>
struct Wire<PointStampedSample> {
  using Message = geometry_msgs_msg_dds__PointStamped_;
  static const dds_topic_descriptor_t* Descriptor() { return &geometry_msgs_msg_dds__PointStamped__desc; }

  struct Encoder {
    std::string frame_id{kBaseFrameId};
    Message message{};
    explicit Encoder(const std::vector<std::string>&) { SetHeader(&message.header, 0, frame_id); }
    const Message* Encode(const PointStampedSample& sample) {
      message.header.stamp = ToTime(sample.stamp_ns);
      message.point = ToPoint(sample.p_BT);
      return &message;
    }
  };

  static bool Decode(const Message& message, PointStampedSample* sample, std::vector<std::string>*) {
    sample->stamp_ns = FromTime(message.header.stamp);
    sample->p_BT = FromPoint(message.point);
    return true;
  }
};

template <>
struct Wire<TargetsSample> {
  using Message = pointguard_msgs_msg_dds__Targets_;
  using Target = pointguard_msgs_msg_dds__Target_;
  static const dds_topic_descriptor_t* Descriptor() { return &pointguard_msgs_msg_dds__Targets__desc; }

  struct Encoder {
    std::string frame_id{kBaseFrameId};
    std::array<Target, TargetsSample::kCapacity> targets{};
    Message message{};
    explicit Encoder(const std::vector<std::string>&) {
      SetHeader(&message.header, 0, frame_id);
      message.targets = {TargetsSample::kCapacity, 0, targets.data(), false};
    }
    const Message* Encode(const TargetsSample& sample) {
      if (sample.count > TargetsSample::kCapacity) return nullptr;
      message.header.stamp = ToTime(sample.stamp_ns);
      for (std::uint32_t i = 0; i < sample.count; ++i) {
        const TargetSample& in = sample.targets[i];
        Target& out = targets[i];
        out.id = in.id;
        out.hand = static_cast<std::uint8_t>(in.hand);
        out.position = ToPoint(in.p_BT);
        out.velocity = {in.v_BT.x(), in.v_BT.y(), in.v_BT.z()};
        out.visible = in.visible;
        out.stale_age = in.stale_age;
        out.stamp = ToTime(in.stamp_ns);
      }
      message.targets._length = sample.count;
      return &message;
    }
  };

  static bool Decode(const Message& message, TargetsSample* sample, std::vector<std::string>*) {
    if (message.targets._length > TargetsSample::kCapacity) return false;
    sample->stamp_ns = FromTime(message.header.stamp);
    sample->count = message.targets._length;
    for (std::uint32_t i = 0; i < sample->count; ++i) {
      const Target& in = message.targets._buffer[i];
      TargetSample& out = sample->targets[i];
      out.id = in.id;
      out.hand = static_cast<Hand>(in.hand);  // any value: the gate checks it
      out.p_BT = FromPoint(in.position);
      out.v_BT = {in.velocity.x, in.velocity.y, in.velocity.z};
      out.visible = in.visible;
      out.stale_age = in.stale_age;
      out.stamp_ns = FromTime(in.stamp);
    }
    return true;
  }
};

template <>
struct Wire<CollisionStatusSample> {
  using Message = pointguard_msgs_msg_dds__CollisionStatus_;
  using Pair = pointguard_msgs_msg_dds__CollisionPair_;
  static const dds_topic_descriptor_t* Descriptor() {
    return &pointguard_msgs_msg_dds__CollisionStatus__desc;
  }

  struct Encoder {
    std::string frame_id{kBaseFrameId};
    std::vector<std::string> names;
    std::array<Pair, CollisionStatusSample::kCapacity> pairs{};
    Message message{};
    explicit Encoder(std::vector<std::string> segment_names) : names(std::move(segment_names)) {
      SetHeader(&message.header, 0, frame_id);
      message.yellow_pairs = {CollisionStatusSample::kCapacity, 0, pairs.data(), false};
    }
    bool EncodePair(const CollisionPairSample& in, Pair* out) const {
      if (in.segment_a >= names.size() || in.segment_b >= names.size()) return false;
      out->segment_a = Chars(names[in.segment_a]);
      out->segment_b = Chars(names[in.segment_b]);
      out->distance = in.distance;
      return true;
    }
    const Message* Encode(const CollisionStatusSample& sample) {
      if (sample.yellow_count > CollisionStatusSample::kCapacity ||
          !EncodePair(sample.closest, &message.closest)) {
        return nullptr;
      }
      for (std::uint32_t i = 0; i < sample.yellow_count; ++i) {
        if (!EncodePair(sample.yellow_pairs[i], &pairs[i])) return nullptr;
      }
      message.header.stamp = ToTime(sample.stamp_ns);
      message.blending = sample.blending;
      message.virtual_force = sample.virtual_force;
      message.zone = static_cast<std::uint8_t>(sample.zone);
      message.witness_a = ToPoint(sample.p_B1);
      message.witness_b = ToPoint(sample.p_B2);
      message.yellow_pairs._length = sample.yellow_count;
      return &message;
    }
  };

  static bool DecodePair(const Pair& in, CollisionPairSample* out, std::vector<std::string>* names) {
    const int a = Intern(in.segment_a, names);
    const int b = Intern(in.segment_b, names);
    if (a < 0 || b < 0) return false;
    out->segment_a = static_cast<std::uint16_t>(a);
    out->segment_b = static_cast<std::uint16_t>(b);
    out->distance = in.distance;
    return true;
  }

  static bool Decode(const Message& message, CollisionStatusSample* sample,
                     std::vector<std::string>* names) {
    if (message.yellow_pairs._length > CollisionStatusSample::kCapacity ||
        !DecodePair(message.closest, &sample->closest, names)) {
      return false;
    }
    sample->yellow_count = message.yellow_pairs._length;
    for (std::uint32_t i = 0; i < sample->yellow_count; ++i) {
      if (!DecodePair(message.yellow_pairs._buffer[i], &sample->yellow_pairs[i], names)) return false;
    }
    sample->stamp_ns = FromTime(message.header.stamp);
    sample->blending = message.blending;
    sample->virtual_force = message.virtual_force;
    sample->zone = static_cast<Zone>(message.zone);
    sample->p_B1 = FromPoint(message.witness_a);
    sample->p_B2 = FromPoint(message.witness_b);
    return true;
  }
};

template <>
struct Wire<CommandSample> {
  using Message = pointguard_msgs_msg_dds__Command_;
  static const dds_topic_descriptor_t* Descriptor() { return &pointguard_msgs_msg_dds__Command__desc; }

  struct Encoder {
    std::string frame_id{kBaseFrameId};
    Message message{};
    explicit Encoder(const std::vector<std::string>&) { SetHeader(&message.header, 0, frame_id); }
    const Message* Encode(const CommandSample& sample) {
      message.header.stamp = ToTime(sample.stamp_ns);
      message.kind = static_cast<std::uint8_t>(sample.kind);
      message.hand = static_cast<std::uint8_t>(sample.hand);
      message.object_radius = sample.object_radius;
      message.object_length = sample.object_length;
      message.avoidance_mode = static_cast<std::uint8_t>(sample.avoidance_mode);
      message.target = ToPoint(sample.p_BT);
      return &message;
    }
  };

  static bool Decode(const Message& message, CommandSample* sample, std::vector<std::string>*) {
    sample->stamp_ns = FromTime(message.header.stamp);
    sample->kind = static_cast<CommandKind>(message.kind);  // any value: the gate checks it
    sample->hand = static_cast<Hand>(message.hand);
    sample->object_radius = message.object_radius;
    sample->object_length = message.object_length;
    sample->avoidance_mode = static_cast<AvoidanceMode>(message.avoidance_mode);
    sample->p_BT = FromPoint(message.target);
    return true;
  }
};

std::string Ddserror(std::string_view what, std::string_view topic, dds_return_t code) {
  return std::string(what) + " " + std::string(topic) + ": " + dds_strretcode(code);
}

// A topic of Sample's type on `participant`, with ROS 2's QoS.
dds_entity_t CreateTopic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
                         std::string_view topic) {
  dds_qos_t* qos = CreateRos2Qos();
  const std::string name(topic);
  const dds_entity_t handle = dds_create_topic(participant.handle(), descriptor, name.c_str(), qos, nullptr);
  dds_delete_qos(qos);
  if (handle < 0) throw std::runtime_error(Ddserror("DDS topic", topic, handle));
  return handle;
}

}  // namespace

dds_qos_t* CreateRos2Qos() {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, kQosHistoryDepth);
  const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(qos, 1, &xcdr1);
  return qos;
}

template <typename Sample>
struct Writer<Sample>::Impl {
  typename Wire<Sample>::Encoder encoder;
  std::string topic_name;
  dds_entity_t topic = 0;
  dds_entity_t writer = 0;
  std::uint64_t errors = 0;
  Impl(std::vector<std::string> names, std::string_view topic_view)
      : encoder(std::move(names)), topic_name(topic_view) {}
};

template <typename Sample>
Writer<Sample>::Writer(const Participant& participant, std::string_view topic,
                       std::vector<std::string> names)
    : impl_(std::make_unique<Impl>(std::move(names), topic)) {
  impl_->topic = CreateTopic(participant, Wire<Sample>::Descriptor(), topic);
  dds_qos_t* qos = CreateRos2Qos();
  impl_->writer = dds_create_writer(participant.handle(), impl_->topic, qos, nullptr);
  dds_delete_qos(qos);
  if (impl_->writer < 0) {
    const dds_return_t error = impl_->writer;
    dds_delete(impl_->topic);
    throw std::runtime_error(Ddserror("DDS writer", topic, error));
  }
  // The type is keyless: this registers its one instance for the writer's lifetime.
  dds_instance_handle_t instance = 0;
  const dds_return_t registered =
      dds_register_instance(impl_->writer, &instance, &impl_->encoder.message);
  if (registered < 0) {
    dds_delete(impl_->writer);
    dds_delete(impl_->topic);
    throw std::runtime_error(Ddserror("DDS register instance", topic, registered));
  }
}

template <typename Sample>
Writer<Sample>::~Writer() {
  dds_delete(impl_->writer);
  dds_delete(impl_->topic);
}

template <typename Sample>
bool Writer<Sample>::Write(const Sample& sample) {
  const auto* message = impl_->encoder.Encode(sample);
  if (message == nullptr || dds_write(impl_->writer, message) < 0) {
    ++impl_->errors;
    return false;
  }
  return true;
}

template <typename Sample>
std::uint64_t Writer<Sample>::errors() const {
  return impl_->errors;
}

template <typename Sample>
std::uint32_t Writer<Sample>::MatchedReaders() const {
  dds_publication_matched_status_t status{};
  if (dds_get_publication_matched_status(impl_->writer, &status) < 0) return 0;
  return status.current_count;
}

template <typename Sample>
dds_entity_t Writer<Sample>::handle() const {
  return impl_->writer;
}

template <typename Sample>
struct Reader<Sample>::Impl {
  static constexpr std::size_t kBatch = 16;  // samples loaned per dds_take
  std::string topic_name;
  dds_entity_t topic = 0;
  dds_entity_t reader = 0;
  dds_entity_t waitset = 0;
  std::vector<std::string> names;
  std::uint64_t malformed = 0;
};

template <typename Sample>
Reader<Sample>::Reader(const Participant& participant, std::string_view topic)
    : impl_(std::make_unique<Impl>()) {
  impl_->topic_name = topic;
  impl_->topic = CreateTopic(participant, Wire<Sample>::Descriptor(), topic);
  dds_qos_t* qos = CreateRos2Qos();
  impl_->reader = dds_create_reader(participant.handle(), impl_->topic, qos, nullptr);
  dds_delete_qos(qos);
  if (impl_->reader < 0) {
    const dds_return_t error = impl_->reader;
    dds_delete(impl_->topic);
    throw std::runtime_error(Ddserror("DDS reader", topic, error));
  }
  impl_->waitset = dds_create_waitset(participant.handle());
  dds_set_status_mask(impl_->reader, DDS_DATA_AVAILABLE_STATUS);
  if (impl_->waitset < 0 || dds_waitset_attach(impl_->waitset, impl_->reader, 0) < 0) {
    dds_delete(impl_->waitset);
    dds_delete(impl_->reader);
    dds_delete(impl_->topic);
    throw std::runtime_error(Ddserror("DDS waitset", topic, impl_->waitset));
  }
}

template <typename Sample>
Reader<Sample>::~Reader() {
  dds_delete(impl_->waitset);
  dds_delete(impl_->reader);
  dds_delete(impl_->topic);
}

template <typename Sample>
std::size_t Reader<Sample>::Take(std::vector<Sample>* out) {
  using Message = typename Wire<Sample>::Message;
  std::size_t taken = 0;
  for (;;) {
    std::array<void*, Impl::kBatch> loans{};  // null first entry: Cyclone lends its buffers
    std::array<dds_sample_info_t, Impl::kBatch> infos{};
    const dds_return_t n = dds_take(impl_->reader, loans.data(), infos.data(), Impl::kBatch,
                                    static_cast<std::uint32_t>(Impl::kBatch));
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[static_cast<std::size_t>(i)].valid_data) continue;
      Sample sample;
      if (Wire<Sample>::Decode(*static_cast<const Message*>(loans[static_cast<std::size_t>(i)]),
                               &sample, &impl_->names)) {
        out->push_back(sample);
        ++taken;
      } else {
        ++impl_->malformed;
      }
    }
    dds_return_loan(impl_->reader, loans.data(), n);
    if (static_cast<std::size_t>(n) < Impl::kBatch) break;
  }
  return taken;
}

template <typename Sample>
bool Reader<Sample>::WaitForData(std::int64_t timeout_ns) {
  const dds_return_t triggered = dds_waitset_wait(impl_->waitset, nullptr, 0, timeout_ns);
  return triggered > 0;
}

template <typename Sample>
const std::vector<std::string>& Reader<Sample>::names() const {
  return impl_->names;
}

template <typename Sample>
std::uint64_t Reader<Sample>::malformed() const {
  return impl_->malformed;
}

template <typename Sample>
std::uint32_t Reader<Sample>::MatchedWriters() const {
  dds_subscription_matched_status_t status{};
  if (dds_get_subscription_matched_status(impl_->reader, &status) < 0) return 0;
  return status.current_count;
}

template <typename Sample>
dds_entity_t Reader<Sample>::handle() const {
  return impl_->reader;
}

template class Writer<JointStateSample>;
template class Writer<PointStampedSample>;
template class Writer<TargetsSample>;
template class Writer<CollisionStatusSample>;
template class Writer<CommandSample>;
template class Reader<JointStateSample>;
template class Reader<PointStampedSample>;
template class Reader<TargetsSample>;
template class Reader<CollisionStatusSample>;
template class Reader<CommandSample>;

template <typename Sample>
const dds_topic_descriptor_t* TopicDescriptor() {
  return Wire<Sample>::Descriptor();
}

template <typename Sample>
bool DecodeMessage(const void* message, Sample* sample, std::vector<std::string>* names) {
  return Wire<Sample>::Decode(*static_cast<const typename Wire<Sample>::Message*>(message), sample, names);
}

#define POINTGUARD_WIRE_DECODE(Sample)                                   \
  template const dds_topic_descriptor_t* TopicDescriptor<Sample>();     \
  template bool DecodeMessage<Sample>(const void*, Sample*, std::vector<std::string>*);
POINTGUARD_WIRE_DECODE(JointStateSample)
POINTGUARD_WIRE_DECODE(PointStampedSample)
POINTGUARD_WIRE_DECODE(TargetsSample)
POINTGUARD_WIRE_DECODE(CollisionStatusSample)
POINTGUARD_WIRE_DECODE(CommandSample)
#undef POINTGUARD_WIRE_DECODE

}  // namespace pointguard::app::dds
