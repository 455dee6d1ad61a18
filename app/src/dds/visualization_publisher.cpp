#include "pointguard/app/dds/visualization_publisher.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/latest_sample.h"
#include "pointguard/app/dds/topics.h"
#include "pointguard/control/distance.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace pointguard::app::dds {
namespace {

using Marker = visualization_msgs_msg_dds__Marker_;
using Point = geometry_msgs_msg_dds__Point_;
using Color = std_msgs_msg_dds__ColorRGBA_;
using TransformStamped = geometry_msgs_msg_dds__TransformStamped_;

constexpr std::int64_t kNsPerS = 1'000'000'000;

// Cyclone's C messages hold non-const pointers but only read them on write.
char* Chars(const std::string& text) { return const_cast<char*>(text.c_str()); }
char kEmpty[] = "";

builtin_interfaces_msg_dds__Time_ ToTime(std::int64_t stamp_ns) {
  std::int64_t sec = stamp_ns / kNsPerS;
  std::int64_t nanosec = stamp_ns % kNsPerS;
  if (nanosec < 0) {
    sec -= 1;
    nanosec += kNsPerS;
  }
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(nanosec)};
}

Point ToPoint(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

geometry_msgs_msg_dds__Quaternion_ ToQuaternion(const Eigen::Quaterniond& q) { return {q.x(), q.y(), q.z(), q.w()}; }

constexpr Color kGreen{0.20f, 0.75f, 0.30f, 1.0f};
constexpr Color kYellow{1.00f, 0.80f, 0.05f, 1.0f};
constexpr Color kRed{0.90f, 0.15f, 0.10f, 1.0f};
constexpr Color kVirtual{0.60f, 0.30f, 0.90f, 0.35f};  // gaze capsules, held objects
constexpr Color kWhite{1.0f, 1.0f, 1.0f, 1.0f};
constexpr Color kTracked{1.00f, 0.55f, 0.05f, 1.0f};
constexpr Color kTrackedStale{0.60f, 0.45f, 0.30f, 0.8f};
constexpr Color kTruth{0.95f, 0.95f, 0.95f, 0.9f};
constexpr Color kGoal{0.15f, 0.45f, 1.00f, 1.0f};

// One marker with the storage its pointers refer to.
struct MarkerSlot {
  const std::string* ns = nullptr;
  const std::string* frame = nullptr;
  std::int32_t id = 0;
  std::int32_t type = 0;
  std::int32_t action = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();
  Color color{};
  std::array<Point, 2> points{};
  std::uint32_t point_count = 0;
  std::array<char, 96> text{};
};

dds_entity_t Check(dds_entity_t entity, const char* what, std::string_view topic) {
  if (entity < 0) {
    throw std::runtime_error(std::string(what) + " " + std::string(topic) + ": " + dds_strretcode(entity));
  }
  return entity;
}

}  // namespace

struct VisualizationPublisher::Impl {
  const control::RobotModel& model;
  VisualizationConfig config;
  std::string urdf;
  std::vector<view::FixedFrame> fixed;
  dds_entity_t topics[4] = {0, 0, 0, 0};
  dds_entity_t description_writer = 0, tf_static_writer = 0, tf_writer = 0, marker_writer = 0;

  LatestSample<VisualizationSample> state;
  LatestSample<TargetsSample> targets;
  std::atomic<std::uint64_t> states_pushed{0};
  std::atomic<std::uint64_t> tf_written{0}, markers_written{0}, static_written{0}, write_errors{0};
  std::atomic<bool> stop{false};
  std::thread thread;

  // The publisher thread's own buffers, built once.
  std::vector<std::string> joint_frames, parent_frames;
  std::vector<TransformStamped> transforms;
  const std::string world_frame{view::kWorldFrame};
  const std::string base_frame{kBaseFrameId};
  const std::string ns_segments{"segments"}, ns_virtual{"virtual"}, ns_closest{"closest"}, ns_targets{"targets"},
      ns_goals{"goals"};
  std::vector<MarkerSlot> slots;
  std::vector<Marker> markers;
  std::vector<std::uint8_t> zone_of_segment;

  Impl(const control::RobotModel& m, VisualizationConfig c) : model(m), config(std::move(c)) {}

  dds_entity_t Writer(const Participant& participant, int index, const dds_topic_descriptor_t* descriptor,
                      std::string_view topic, bool latched) {
    dds_qos_t* qos = CreateRos2Qos();
    if (latched) {  // as ROS 2's robot_state_publisher and static_transform_broadcaster
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    }
    const std::string name(topic);
    topics[index] = Check(dds_create_topic(participant.handle(), descriptor, name.c_str(), qos, nullptr), "DDS topic", topic);
    const dds_entity_t writer = dds_create_writer(participant.handle(), topics[index], qos, nullptr);
    dds_delete_qos(qos);
    return Check(writer, "DDS writer", topic);
  }

  void Count(dds_return_t result, std::atomic<std::uint64_t>* written) {
    (result >= 0 ? *written : write_errors).fetch_add(1, std::memory_order_relaxed);
  }

  void PublishStatic(std::int64_t stamp_ns) {
    std_msgs_msg_dds__String_ description{Chars(urdf)};
    Count(dds_write(description_writer, &description), &static_written);
    std::vector<TransformStamped> statics(fixed.size());
    for (std::size_t i = 0; i < fixed.size(); ++i) {
      const view::FixedFrame& f = fixed[i];
      statics[i].header = {ToTime(stamp_ns), Chars(f.parent)};
      statics[i].child_frame_id = Chars(f.name);
      statics[i].transform = {{f.X_PF.translation().x(), f.X_PF.translation().y(), f.X_PF.translation().z()},
                              ToQuaternion(Eigen::Quaterniond(f.X_PF.linear()))};
    }
    tf2_msgs_msg_dds__TFMessage_ message{};
    const auto n = static_cast<std::uint32_t>(statics.size());
    message.transforms = {n, n, statics.data(), false};
    Count(dds_write(tf_static_writer, &message), &static_written);
  }

  void PublishTf(const VisualizationSample& s) {
    const auto n = static_cast<std::uint32_t>(model.num_joints());
    if (s.joint_count != n) {
      write_errors.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    for (std::uint32_t j = 0; j < n; ++j) {
      const Eigen::Isometry3d X_PJ = control::JointTransform(model.joint(static_cast<int>(j)), s.q[j]);
      TransformStamped& t = transforms[j];
      t.header.stamp = ToTime(s.stamp_ns);
      t.transform.translation = {X_PJ.translation().x(), X_PJ.translation().y(), X_PJ.translation().z()};
      t.transform.rotation = ToQuaternion(Eigen::Quaterniond(X_PJ.linear()));
    }
    tf2_msgs_msg_dds__TFMessage_ message{};
    message.transforms = {n, n, transforms.data(), false};
    Count(dds_write(tf_writer, &message), &tf_written);
  }

  MarkerSlot& Add(const std::string& ns, const std::string& frame, std::int32_t id, std::int32_t type) {
    MarkerSlot& m = slots.emplace_back();
    m.ns = &ns;
    m.frame = &frame;
    m.id = id;
    m.type = type;
    m.action = visualization_msgs_msg_dds__Marker_Constants_ADD;
    return m;
  }
  void Delete(const std::string& ns, std::int32_t id) {
    Add(ns, world_frame, id, visualization_msgs_msg_dds__Marker_Constants_SPHERE).action =
        visualization_msgs_msg_dds__Marker_Constants_DELETE;
  }
  void Sphere(const std::string& ns, const std::string& frame, std::int32_t id, const Eigen::Vector3d& p,
              double diameter, Color color, std::int32_t type = visualization_msgs_msg_dds__Marker_Constants_SPHERE) {
    MarkerSlot& m = Add(ns, frame, id, type);
    m.position = p;
    m.scale = Eigen::Vector3d::Constant(diameter);
    m.color = color;
  }

  Color ZoneColor(std::uint16_t segment) const {
    switch (segment < zone_of_segment.size() ? zone_of_segment[segment] : 0) {
      case 2: return kRed;
      case 1: return kYellow;
      default: return kGreen;
    }
  }

  std::string_view SegmentName(std::uint16_t s) const {
    return s < config.segment_names.size() ? std::string_view(config.segment_names[s]) : std::string_view("?");
  }

  void PublishMarkers(const VisualizationSample& s, const TargetsSample* tracked) {
    slots.clear();
    // A segment's zone is its closest pair's: the nearest of the yellow-zone pairs it is in.
    zone_of_segment.assign(s.segment_count, 0);
    for (std::uint32_t i = 0; i < s.near_count; ++i) {
      const CollisionPairSample& pair = s.near_pairs[i];
      const std::uint8_t zone = pair.distance <= config.d_b ? 2 : pair.distance <= config.d_a ? 1 : 0;
      for (const std::uint16_t seg : {pair.segment_a, pair.segment_b}) {
        if (seg < zone_of_segment.size()) zone_of_segment[seg] = std::max(zone_of_segment[seg], zone);
      }
    }
    const std::size_t robot_segments = model.segments().size();
    for (std::uint32_t k = 0; k < s.primitive_count; ++k) {
      const VisualPrimitive& p = s.primitives[k];
      const bool robot = p.segment < robot_segments;
      const std::string& ns = robot ? ns_segments : ns_virtual;
      const auto id = static_cast<std::int32_t>(2 * k);
      if (p.segment >= s.segment_count || !s.segment_enabled[p.segment]) {
        Delete(ns, id);
        Delete(ns, id + 1);
        continue;
      }
      const Color color = robot ? ZoneColor(p.segment) : kVirtual;
      const Eigen::Vector3d axis = p.b - p.a;
      if (!p.capsule || axis.norm() < 1e-9) {
        Sphere(ns, world_frame, id, p.a, 2 * p.radius, color);
        continue;
      }
      MarkerSlot& body = Add(ns, world_frame, id, visualization_msgs_msg_dds__Marker_Constants_CYLINDER);
      body.position = 0.5 * (p.a + p.b);
      body.orientation = Eigen::Quaterniond(control::RotationFromZ(axis));  // cylinders run along z
      body.scale = {2 * p.radius, 2 * p.radius, axis.norm()};
      body.color = color;
      MarkerSlot& ends = Add(ns, world_frame, id + 1, visualization_msgs_msg_dds__Marker_Constants_SPHERE_LIST);
      ends.scale = Eigen::Vector3d::Constant(2 * p.radius);
      ends.color = color;
      ends.points = {ToPoint(p.a), ToPoint(p.b)};
      ends.point_count = 2;
    }
    if (s.has_closest) {
      MarkerSlot& line = Add(ns_closest, world_frame, 0, visualization_msgs_msg_dds__Marker_Constants_LINE_LIST);
      line.scale = {0.004, 0, 0};  // line width [m]
      line.color = kWhite;
      line.points = {ToPoint(s.p_WA), ToPoint(s.p_WB)};
      line.point_count = 2;
      MarkerSlot& label = Add(ns_closest, world_frame, 1, visualization_msgs_msg_dds__Marker_Constants_TEXT_VIEW_FACING);
      label.position = 0.5 * (s.p_WA + s.p_WB) + Eigen::Vector3d(0, 0, 0.05);
      label.scale = {0, 0, 0.03};  // text height [m]
      label.color = kWhite;
      const std::string_view a = SegmentName(s.closest.segment_a), b = SegmentName(s.closest.segment_b);
      std::snprintf(label.text.data(), label.text.size(), "%.*s - %.*s: %.1f mm", static_cast<int>(a.size()), a.data(),
                    static_cast<int>(b.size()), b.data(), 1e3 * s.closest.distance);
    } else {
      Delete(ns_closest, 0);
      Delete(ns_closest, 1);
    }
    for (std::size_t h = 0; h < s.hands.size(); ++h) {
      const HandVisual& hand = s.hands[h];
      const auto id = static_cast<std::int32_t>(h);
      if (hand.has_goal) {
        Sphere(ns_goals, world_frame, id, hand.p_W_goal, 0.03, kGoal, visualization_msgs_msg_dds__Marker_Constants_CUBE);
      } else {
        Delete(ns_goals, id);
      }
      if (hand.has_true) {
        Sphere(ns_targets, world_frame, id + 2, hand.p_W_true, 0.025, kTruth);
      } else {
        Delete(ns_targets, id + 2);
      }
      const TargetSample* target = nullptr;
      for (std::uint32_t i = 0; tracked != nullptr && i < tracked->count && i < TargetsSample::kCapacity; ++i) {
        if (static_cast<std::size_t>(tracked->targets[i].hand) == h) {
          target = &tracked->targets[i];
          break;
        }
      }
      if (target != nullptr && target->p_BT.allFinite()) {
        Sphere(ns_targets, base_frame, id, target->p_BT, 0.04, target->visible ? kTracked : kTrackedStale);
      } else {
        Delete(ns_targets, id);
      }
    }

    markers.assign(slots.size(), Marker{});
    for (std::size_t i = 0; i < slots.size(); ++i) {
      const MarkerSlot& slot = slots[i];
      Marker& m = markers[i];
      m.header = {ToTime(s.stamp_ns), Chars(*slot.frame)};
      m.ns = Chars(*slot.ns);
      m.id = slot.id;
      m.type = slot.type;
      m.action = slot.action;
      m.pose = {ToPoint(slot.position), ToQuaternion(slot.orientation)};
      m.scale = {slot.scale.x(), slot.scale.y(), slot.scale.z()};
      m.color = slot.color;
      m.lifetime = {0, 0};  // forever: replaced by the next array
      m.frame_locked = false;
      m.points = {slot.point_count, slot.point_count, const_cast<Point*>(slot.points.data()), false};
      m.colors = {0, 0, nullptr, false};
      m.texture_resource = kEmpty;
      m.texture.header = {ToTime(0), kEmpty};
      m.texture.format = kEmpty;
      m.texture.data = {0, 0, nullptr, false};
      m.uv_coordinates = {0, 0, nullptr, false};
      m.text = slot.text[0] != '\0' ? const_cast<char*>(slot.text.data()) : kEmpty;
      m.mesh_resource = kEmpty;
      m.mesh_file.filename = kEmpty;
      m.mesh_file.data = {0, 0, nullptr, false};
      m.mesh_use_embedded_materials = false;
    }
    visualization_msgs_msg_dds__MarkerArray_ message{};
    const auto n = static_cast<std::uint32_t>(markers.size());
    message.markers = {n, n, markers.data(), false};
    Count(dds_write(marker_writer, &message), &markers_written);
  }

  void Run() {
    using Clock = std::chrono::steady_clock;
    const auto period = std::chrono::nanoseconds(std::llround(1e9 / config.tf_rate_hz));
    auto next = Clock::now();
    bool has_state = false, has_targets = false, targets_changed = false;
    std::int64_t period_index = 0;
    while (!stop.load(std::memory_order_acquire)) {
      next += period;
      if (next < Clock::now()) next = Clock::now() + period;  // fell behind: no burst to catch up
      std::this_thread::sleep_until(next);
      const bool fresh = state.Take();
      has_state = has_state || fresh;
      if (targets.Take()) has_targets = targets_changed = true;
      if (!has_state) continue;
      if (fresh) PublishTf(state.value());
      if (period_index++ % std::max(1, config.markers_every) == 0 && (fresh || targets_changed)) {
        PublishMarkers(state.value(), has_targets ? &targets.value() : nullptr);
        targets_changed = false;
      }
    }
  }
};

VisualizationPublisher::VisualizationPublisher(const Participant& participant, const control::RobotModel& model,
                                               VisualizationConfig config)
    : impl_(std::make_unique<Impl>(model, std::move(config))) {
  Impl& impl = *impl_;
  if (!(impl.config.tf_rate_hz > 0.0 && impl.config.tf_rate_hz <= 1000.0)) {
    throw std::invalid_argument("visualisation: tf_rate_hz " + std::to_string(impl.config.tf_rate_hz) +
                                " is not in (0, 1000]");
  }
  impl.fixed = view::FixedFrames(model, impl.config.cameras);
  impl.urdf = view::RobotUrdf(model, impl.fixed);
  for (int j = 0; j < model.num_joints(); ++j) {
    impl.joint_frames.push_back(model.joint(j).name);
    impl.parent_frames.push_back(view::LinkFrame(model, model.joint(j).parent));
  }
  impl.transforms.resize(impl.joint_frames.size());
  for (std::size_t j = 0; j < impl.transforms.size(); ++j) {
    impl.transforms[j].header.frame_id = Chars(impl.parent_frames[j]);
    impl.transforms[j].child_frame_id = Chars(impl.joint_frames[j]);
  }
  impl.slots.reserve(2 * VisualizationSample::kMaxPrimitives + 16);
  try {
    impl.description_writer =
        impl.Writer(participant, 0, &std_msgs_msg_dds__String__desc, kRobotDescriptionTopic, true);
    impl.tf_static_writer = impl.Writer(participant, 1, &tf2_msgs_msg_dds__TFMessage__desc, kTfStaticTopic, true);
    impl.tf_writer = impl.Writer(participant, 2, &tf2_msgs_msg_dds__TFMessage__desc, kTfTopic, false);
    impl.marker_writer =
        impl.Writer(participant, 3, &visualization_msgs_msg_dds__MarkerArray__desc, kMarkersTopic, false);
  } catch (...) {
    for (const dds_entity_t e : {impl.description_writer, impl.tf_static_writer, impl.tf_writer, impl.marker_writer,
                                 impl.topics[0], impl.topics[1], impl.topics[2], impl.topics[3]}) {
      if (e > 0) dds_delete(e);
    }
    throw;
  }
  impl.PublishStatic(WallClockNs());
  impl.thread = std::thread([this] { impl_->Run(); });
}

VisualizationPublisher::~VisualizationPublisher() {
  impl_->stop.store(true, std::memory_order_release);
  impl_->thread.join();
  for (const dds_entity_t e : {impl_->description_writer, impl_->tf_static_writer, impl_->tf_writer,
                               impl_->marker_writer, impl_->topics[0], impl_->topics[1], impl_->topics[2],
                               impl_->topics[3]}) {
    dds_delete(e);
  }
}

void VisualizationPublisher::PushState(const VisualizationSample& sample) noexcept {
  impl_->state.Push(sample);
  impl_->states_pushed.fetch_add(1, std::memory_order_relaxed);
}

void VisualizationPublisher::PushTargets(const TargetsSample& sample) noexcept { impl_->targets.Push(sample); }

const std::string& VisualizationPublisher::urdf() const { return impl_->urdf; }

VisualizationStats VisualizationPublisher::stats() const {
  VisualizationStats s;
  s.states_pushed = impl_->states_pushed.load(std::memory_order_relaxed);
  s.tf_written = impl_->tf_written.load(std::memory_order_relaxed);
  s.markers_written = impl_->markers_written.load(std::memory_order_relaxed);
  s.static_written = impl_->static_written.load(std::memory_order_relaxed);
  s.write_errors = impl_->write_errors.load(std::memory_order_relaxed);
  return s;
}

std::uint32_t VisualizationPublisher::MatchedMarkerReaders() const {
  dds_publication_matched_status_t status{};
  if (dds_get_publication_matched_status(impl_->marker_writer, &status) < 0) return 0;
  return status.current_count;
}

std::unique_ptr<VisualizationPublisher> MakeVisualizationPublisher(const Participant& participant,
                                                                   const control::Controller& controller,
                                                                   const std::optional<view::CameraMount>& cameras) {
  VisualizationConfig config;
  for (int s = 0; s < controller.world().num_segments(); ++s) config.segment_names.push_back(controller.world().segment_name(s));
  config.d_a = controller.config().d_a;
  config.d_b = controller.config().d_b;
  config.cameras = cameras;
  return std::make_unique<VisualizationPublisher>(participant, controller.model(), std::move(config));
}

}  // namespace pointguard::app::dds
