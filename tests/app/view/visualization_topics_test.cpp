// The visualisation topics read back by subscribers built from the ROS 2 message definitions
// (app/dds/idl): the types and QoS each writer announces (as a ROS 2 node discovers them),
// robot_description and tf_static for a late joiner, and TF and markers that follow the state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

#include <urdf_parser/urdf_parser.h>

#include "app/dds_test_support.h"
#include "support/allocation_counter.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/visualization_publisher.h"
#include "pointguard/control/controller.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "std_msgs/msg/String.h"
#include "tf2_msgs/msg/TFMessage.h"
#include "visualization_msgs/msg/MarkerArray.h"

namespace pointguard::app::dds {
namespace {

using testing::ClaimTestDomainId;
using testing::LoopbackConfig;
using testing::WaitFor;

const control::RobotModel& Humanoid() {
  static const control::RobotModel model = robot_sim::LoadRobotModel(robot_sim::DefaultRobotModelPath());
  return model;
}

// A reader of one topic with the given durability, taking Cyclone's loaned C messages.
template <typename Message>
class RawReader {
 public:
  RawReader(const Participant& participant, const dds_topic_descriptor_t* descriptor, std::string_view topic,
            bool transient_local) {
    dds_qos_t* qos = CreateRos2Qos();
    if (transient_local) {
      dds_qset_durability(qos, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 1);
    }
    topic_ = dds_create_topic(participant.handle(), descriptor, std::string(topic).c_str(), qos, nullptr);
    reader_ = dds_create_reader(participant.handle(), topic_, qos, nullptr);
    dds_delete_qos(qos);
    EXPECT_GT(reader_, 0) << "reader of " << topic;
  }
  ~RawReader() {
    dds_delete(reader_);
    dds_delete(topic_);
  }
  // Calls `visit` on every valid sample taken, until `enough` holds or 5 s passed.
  template <typename Visit>
  bool TakeUntil(Visit visit, const std::function<bool()>& enough) {
    return WaitFor([&] {
      void* loans[8] = {nullptr};
      dds_sample_info_t infos[8];
      const dds_return_t n = dds_take(reader_, loans, infos, 8, 8);
      for (dds_return_t i = 0; i < n; ++i) {
        if (infos[i].valid_data) visit(*static_cast<const Message*>(loans[i]));
      }
      if (n > 0) dds_return_loan(reader_, loans, n);
      return enough();
    });
  }

 private:
  dds_entity_t topic_ = 0;
  dds_entity_t reader_ = 0;
};

// What a subscriber discovers of each writer: type name and QoS, by topic name.
struct Announced {
  std::string type_name;
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
  dds_history_kind_t history = DDS_HISTORY_KEEP_ALL;
  std::int32_t depth = 0;
  bool xcdr1 = false;
};

std::map<std::string, Announced> DiscoverWriters(const Participant& participant, std::size_t count) {
  std::map<std::string, Announced> found;
  const dds_entity_t reader = dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  WaitFor([&] {
    void* loans[16] = {nullptr};
    dds_sample_info_t infos[16];
    const dds_return_t n = dds_read(reader, loans, infos, 16, 16);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!infos[i].valid_data) continue;
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(loans[i]);
      Announced a;
      a.type_name = e->type_name;
      dds_qget_durability(e->qos, &a.durability);
      dds_duration_t blocking = 0;
      dds_qget_reliability(e->qos, &a.reliability, &blocking);
      dds_qget_history(e->qos, &a.history, &a.depth);
      uint32_t reps = 0;
      dds_data_representation_id_t* ids = nullptr;
      if (dds_qget_data_representation(e->qos, &reps, &ids) && reps > 0) {
        a.xcdr1 = ids[0] == DDS_DATA_REPRESENTATION_XCDR1;
        dds_free(ids);
      }
      found[e->topic_name] = a;
    }
    if (n > 0) dds_return_loan(reader, loans, n);
    return found.size() >= count;
  });
  dds_delete(reader);
  return found;
}

TEST(VisualizationTopics, EachWriterAnnouncesItsRos2TypeAndQos) {
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  control::Controller controller(Humanoid(), control::ControllerConfig::FromModel(Humanoid()));
  const auto publisher = MakeVisualizationPublisher(participant, controller, view::HeadCameraMount(Humanoid()));
  const std::map<std::string, Announced> writers = DiscoverWriters(participant, 4);
  const struct {
    std::string_view topic, type;
    dds_durability_kind_t durability;
    std::int32_t depth;
  } expected[] = {
      {kRobotDescriptionTopic, "std_msgs::msg::dds_::String_", DDS_DURABILITY_TRANSIENT_LOCAL, 1},
      {kTfStaticTopic, "tf2_msgs::msg::dds_::TFMessage_", DDS_DURABILITY_TRANSIENT_LOCAL, 1},
      {kTfTopic, "tf2_msgs::msg::dds_::TFMessage_", DDS_DURABILITY_VOLATILE, 10},
      {kMarkersTopic, "visualization_msgs::msg::dds_::MarkerArray_", DDS_DURABILITY_VOLATILE, 10},
  };
  for (const auto& e : expected) {
    const auto it = writers.find(std::string(e.topic));
    ASSERT_NE(it, writers.end()) << "no writer discovered on " << e.topic;
    EXPECT_EQ(it->second.type_name, e.type) << e.topic;
    EXPECT_EQ(it->second.durability, e.durability) << e.topic;
    EXPECT_EQ(it->second.reliability, DDS_RELIABILITY_RELIABLE) << e.topic;
    EXPECT_EQ(it->second.history, DDS_HISTORY_KEEP_LAST) << e.topic;
    EXPECT_EQ(it->second.depth, e.depth) << e.topic;
    EXPECT_TRUE(it->second.xcdr1) << e.topic << " must be XCDR1, as rmw_cyclonedds writes";
  }
  EXPECT_EQ(kStringType, "std_msgs::msg::dds_::String_");
  EXPECT_EQ(kTfMessageType, "tf2_msgs::msg::dds_::TFMessage_");
  EXPECT_EQ(kMarkerArrayType, "visualization_msgs::msg::dds_::MarkerArray_");
}

TEST(VisualizationTopics, ALateJoinerGetsTheRobotDescriptionAndTheStaticFrames) {
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  control::Controller controller(Humanoid(), control::ControllerConfig::FromModel(Humanoid()));
  const auto publisher = MakeVisualizationPublisher(participant, controller, view::HeadCameraMount(Humanoid()));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // published well before anyone listens

  // Readers created after the writes (a process holds one participant per domain; bench_dds's
  // subscriber child is the late joiner in another process).
  const Participant& late = participant;
  RawReader<std_msgs_msg_dds__String_> description(late, &std_msgs_msg_dds__String__desc, kRobotDescriptionTopic, true);
  RawReader<tf2_msgs_msg_dds__TFMessage_> statics(late, &tf2_msgs_msg_dds__TFMessage__desc, kTfStaticTopic, true);
  std::string urdf;
  ASSERT_TRUE(description.TakeUntil([&](const auto& m) { urdf = m.data; }, [&] { return !urdf.empty(); }))
      << "a late joiner did not receive rt/robot_description";
  EXPECT_EQ(urdf, publisher->urdf());
  const urdf::ModelInterfaceSharedPtr parsed = urdf::parseURDF(urdf);
  ASSERT_TRUE(parsed) << "urdfdom rejects the published robot_description";
  EXPECT_EQ(parsed->getRoot()->name, "world");

  std::map<std::string, std::string> parent_of;
  ASSERT_TRUE(statics.TakeUntil(
      [&](const auto& m) {
        for (std::uint32_t i = 0; i < m.transforms._length; ++i) {
          parent_of[m.transforms._buffer[i].child_frame_id] = m.transforms._buffer[i].header.frame_id;
        }
      },
      [&] { return !parent_of.empty(); }))
      << "a late joiner did not receive rt/tf_static";
  EXPECT_EQ(parent_of["base"], "heel_yaw");  // B's alias on the model's base link
  EXPECT_EQ(parent_of["camera0_optical_frame"], "head_tilt");
  EXPECT_EQ(parent_of["camera1_optical_frame"], "head_tilt");
  EXPECT_EQ(parent_of["r_hand_tip"], "r_wrist_yaw");
  for (const auto& [child, parent] : parent_of) {
    EXPECT_TRUE(parsed->getLink(child)) << child << " is on tf_static but not a link of the URDF";
    EXPECT_TRUE(parsed->getLink(parent)) << parent << " is on tf_static but not a link of the URDF";
  }
}

// A state with the right hand 5 mm from the body: the hand and body segments red, a forearm in
// the yellow zone, the rest green.
VisualizationSample StateOf(const control::Controller& controller, const Eigen::VectorXd& q, std::int64_t stamp) {
  VisualizationSample s;
  FillVisualization(controller, q, stamp, {std::optional<Eigen::Vector3d>(Eigen::Vector3d(0.5, -0.2, 0.9)), std::nullopt}, &s);
  const control::RobotModel& model = controller.model();
  s.has_closest = true;
  s.closest = {static_cast<std::uint16_t>(model.SegmentIndex("r_hand")), static_cast<std::uint16_t>(model.SegmentIndex("body")), 0.005};
  s.p_WA = {0.2, -0.1, 0.8};
  s.p_WB = {0.2, -0.1, 0.795};
  s.near_count = 2;
  s.near_pairs[0] = s.closest;
  s.near_pairs[1] = {static_cast<std::uint16_t>(model.SegmentIndex("r_forearm")), static_cast<std::uint16_t>(model.SegmentIndex("l_forearm")), 0.03};
  return s;
}

TEST(VisualizationTopics, TfAndMarkersFollowThePushedState) {
  const control::RobotModel& model = Humanoid();
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  control::Controller controller(model, control::ControllerConfig::FromModel(model));
  Eigen::VectorXd q = model.rest_configuration();
  q[model.JointIndex("r_elbow")] = -0.7;
  controller.Step(q);
  const auto publisher = MakeVisualizationPublisher(participant, controller, view::HeadCameraMount(model));
  RawReader<tf2_msgs_msg_dds__TFMessage_> tf(participant, &tf2_msgs_msg_dds__TFMessage__desc, kTfTopic, false);
  RawReader<visualization_msgs_msg_dds__MarkerArray_> markers(participant, &visualization_msgs_msg_dds__MarkerArray__desc,
                                                              kMarkersTopic, false);
  ASSERT_TRUE(WaitFor([&] { return publisher->MatchedMarkerReaders() > 0; }));
  const std::int64_t stamp = 1'700'000'000'123'456'789;
  const VisualizationSample state = StateOf(controller, q, stamp);

  std::map<std::string, std::pair<std::string, Eigen::Vector3d>> tf_of;  // child -> parent, translation
  std::int64_t tf_stamp = 0;
  ASSERT_TRUE(tf.TakeUntil(
      [&](const auto& m) {
        for (std::uint32_t i = 0; i < m.transforms._length; ++i) {
          const auto& t = m.transforms._buffer[i];
          tf_of[t.child_frame_id] = {t.header.frame_id, {t.transform.translation.x, t.transform.translation.y, t.transform.translation.z}};
          tf_stamp = std::int64_t{t.header.stamp.sec} * 1'000'000'000 + t.header.stamp.nanosec;
        }
      },
      [&] {
        publisher->PushState(state);
        return tf_of.size() == static_cast<std::size_t>(model.num_joints());
      }))
      << "rt/tf did not carry every joint's link";
  EXPECT_EQ(tf_stamp, stamp);
  EXPECT_EQ(tf_of["heel_x"].first, "world");
  EXPECT_EQ(tf_of["r_elbow"].first, "r_shoulder_yaw");
  const Eigen::Isometry3d X_PJ = control::JointTransform(model.joint(model.JointIndex("r_elbow")), -0.7);
  EXPECT_LT((tf_of["r_elbow"].second - X_PJ.translation()).norm(), 1e-12);

  struct Seen {
    std::string frame;
    std::int32_t type, action;
    Eigen::Vector4f rgba;
    std::vector<Eigen::Vector3d> points;
    std::string text;
  };
  std::map<std::pair<std::string, int>, Seen> seen;
  ASSERT_TRUE(markers.TakeUntil(
      [&](const auto& array) {
        for (std::uint32_t i = 0; i < array.markers._length; ++i) {
          const auto& m = array.markers._buffer[i];
          Seen s{m.header.frame_id, m.type, m.action, {m.color.r, m.color.g, m.color.b, m.color.a}, {}, m.text};
          for (std::uint32_t k = 0; k < m.points._length; ++k) s.points.emplace_back(m.points._buffer[k].x, m.points._buffer[k].y, m.points._buffer[k].z);
          seen[{m.ns, m.id}] = s;
        }
      },
      [&] {
        publisher->PushState(state);
        return seen.count({"closest", 1}) > 0;
      }))
      << "no MarkerArray with the closest pair";
  // Primitive k of the sample is markers 2k (cylinder or sphere) and 2k+1 (a capsule's ends).
  auto first_primitive_of = [&](const std::string& segment) {
    const int s = controller.world().FindSegment(segment);
    for (std::uint32_t k = 0; k < state.primitive_count; ++k) {
      if (state.primitives[k].segment == s) return static_cast<int>(k);
    }
    return -1;
  };
  const Seen& hand = seen.at({"segments", 2 * first_primitive_of("r_hand")});
  EXPECT_EQ(hand.frame, "world");
  EXPECT_EQ(hand.type, visualization_msgs_msg_dds__Marker_Constants_CYLINDER);
  EXPECT_GT(hand.rgba[0], 0.8f) << "r_hand at d <= d_b must be red";
  EXPECT_LT(hand.rgba[1], 0.3f);
  const Seen& forearm = seen.at({"segments", 2 * first_primitive_of("r_forearm") + 1});
  EXPECT_EQ(forearm.type, visualization_msgs_msg_dds__Marker_Constants_SPHERE_LIST);
  EXPECT_GT(forearm.rgba[0], 0.8f) << "r_forearm with d_b < d <= d_a must be yellow";
  EXPECT_GT(forearm.rgba[1], 0.7f);
  ASSERT_EQ(forearm.points.size(), 2u);
  const Seen& head = seen.at({"segments", 2 * first_primitive_of("head")});
  EXPECT_EQ(head.type, visualization_msgs_msg_dds__Marker_Constants_SPHERE);
  EXPECT_GT(head.rgba[1], 0.6f) << "head, in no yellow pair, must be green";
  EXPECT_LT(head.rgba[0], 0.4f);
  const Seen& line = seen.at({"closest", 0});
  EXPECT_EQ(line.type, visualization_msgs_msg_dds__Marker_Constants_LINE_LIST);
  ASSERT_EQ(line.points.size(), 2u);
  EXPECT_EQ(line.points[0], state.p_WA);
  EXPECT_EQ(line.points[1], state.p_WB);
  EXPECT_EQ(seen.at({"closest", 1}).text, "r_hand - body: 5.0 mm");
  EXPECT_EQ(seen.at({"targets", 2}).action, visualization_msgs_msg_dds__Marker_Constants_ADD) << "the right hand's true target";
  EXPECT_EQ(seen.at({"targets", 3}).action, visualization_msgs_msg_dds__Marker_Constants_DELETE) << "no left truth";
  // Gaze capsules are off: their markers are deleted.
  const int gaze = controller.gaze_segment(control::Hand::kRight);
  for (std::uint32_t k = 0; k < state.primitive_count; ++k) {
    if (state.primitives[k].segment == gaze) {
      EXPECT_EQ(seen.at({"virtual", static_cast<int>(2 * k)}).action, visualization_msgs_msg_dds__Marker_Constants_DELETE);
    }
  }
}

TEST(VisualizationTopics, APushNeverAllocatesOrWaits) {
  const control::RobotModel& model = Humanoid();
  Participant participant(ClaimTestDomainId(), LoopbackConfig());
  control::Controller controller(model, control::ControllerConfig::FromModel(model));
  controller.Step(model.rest_configuration());
  const auto publisher = MakeVisualizationPublisher(participant, controller, std::nullopt);
  VisualizationSample sample;
  const Eigen::VectorXd q = model.rest_configuration();
  const std::int64_t before = pointguard::testing::ThreadAllocations();
  for (int i = 0; i < 2000; ++i) {
    FillVisualization(controller, q, i, {}, &sample);
    publisher->PushState(sample);
  }
  EXPECT_EQ(pointguard::testing::ThreadAllocations() - before, 0) << "the control thread's hand-off allocated";
  EXPECT_EQ(publisher->stats().states_pushed, 2000u);
}

}  // namespace
}  // namespace pointguard::app::dds
