// The robot_description URDF read back by urdfdom (an independent parser, ROS's own): every
// link, joint, limit and primitive of the model, the fixed frames, and the rpy convention.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <urdf_parser/urdf_parser.h>

#include "pointguard/app/view/robot_description.h"
#include "pointguard/robot_sim/head_rig.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "support/robot_files.h"

namespace pointguard::app::view {
namespace {

using ::pointguard::testing::Humanoid;

Eigen::Isometry3d FromUrdf(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z).toRotationMatrix();
  return X;
}

TEST(RobotDescription, RollPitchYawRebuildsTheRotationAsUrdfComposesIt) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(angle(rng) / 2, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(angle(rng), Eigen::Vector3d::UnitX())).toRotationMatrix();
    const Eigen::Vector3d rpy = RollPitchYaw(R);
    const Eigen::Matrix3d back = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                  Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX())).toRotationMatrix();
    EXPECT_LT((back - R).norm(), 1e-12) << "rpy " << rpy.transpose();
  }
  // Gimbal lock: pitch +-90 degrees.
  const Eigen::Matrix3d locked = (Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                  Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY())).toRotationMatrix();
  const Eigen::Vector3d rpy = RollPitchYaw(locked);
  const Eigen::Matrix3d back = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX())).toRotationMatrix();
  EXPECT_LT((back - locked).norm(), 1e-12);
}

TEST(RobotDescription, UrdfdomLoadsEveryLinkJointAndPrimitiveOfTheModel) {
  const control::RobotModel& model = Humanoid();
  const std::vector<FixedFrame> fixed = FixedFrames(model, HeadCameraMount(model));
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(RobotUrdf(model, fixed));
  ASSERT_TRUE(urdf) << "urdfdom rejected the URDF";
  EXPECT_EQ(urdf->getName(), model.name());
  EXPECT_EQ(urdf->getRoot()->name, "world");
  std::vector<urdf::LinkSharedPtr> links;
  urdf->getLinks(links);
  EXPECT_EQ(links.size(), static_cast<std::size_t>(model.num_joints()) + 1 + fixed.size());

  for (const control::Joint& joint : model.joints()) {
    const urdf::JointConstSharedPtr u = urdf->getJoint(joint.name);
    ASSERT_TRUE(u) << joint.name;
    EXPECT_EQ(u->type, joint.type == control::JointType::kRevolute ? urdf::Joint::REVOLUTE : urdf::Joint::PRISMATIC);
    EXPECT_EQ(u->child_link_name, joint.name);
    EXPECT_EQ(u->parent_link_name, joint.parent == control::kWorld ? "world" : model.joint(joint.parent).name);
    EXPECT_LT((FromUrdf(u->parent_to_joint_origin_transform).matrix() - joint.X_PJ0.matrix()).norm(), 1e-12) << joint.name;
    EXPECT_LT((Eigen::Vector3d(u->axis.x, u->axis.y, u->axis.z) - joint.axis).norm(), 1e-15) << joint.name;
    ASSERT_TRUE(u->limits) << joint.name;
    EXPECT_EQ(u->limits->lower, joint.lower);
    EXPECT_EQ(u->limits->upper, joint.upper);
    EXPECT_EQ(u->limits->velocity, joint.velocity);
  }

  // Primitives: a sphere is one sphere; a capsule two spheres at its ends and a cylinder between.
  for (const control::Segment& segment : model.segments()) {
    const urdf::LinkConstSharedPtr link = urdf->getLink(LinkFrame(model, segment.link));
    ASSERT_TRUE(link) << segment.name;
    for (const control::Primitive& p : segment.primitives) {
      bool sphere_a = false, sphere_b = false, cylinder = p.kind == control::Primitive::Kind::kSphere;
      for (const urdf::VisualSharedPtr& visual : link->visual_array) {
        const Eigen::Isometry3d X = FromUrdf(visual->origin);
        if (visual->geometry->type == urdf::Geometry::SPHERE) {
          const double r = std::static_pointer_cast<urdf::Sphere>(visual->geometry)->radius;
          if (r != p.radius) continue;
          sphere_a |= (X.translation() - p.a).norm() < 1e-12;
          sphere_b |= (X.translation() - p.b).norm() < 1e-12;
        } else if (visual->geometry->type == urdf::Geometry::CYLINDER) {
          const auto c = std::static_pointer_cast<urdf::Cylinder>(visual->geometry);
          const Eigen::Vector3d z = X.linear().col(2);
          const Eigen::Vector3d half = 0.5 * c->length * z;
          const bool ends = ((X.translation() - half - p.a).norm() < 1e-9 && (X.translation() + half - p.b).norm() < 1e-9) ||
                            ((X.translation() + half - p.a).norm() < 1e-9 && (X.translation() - half - p.b).norm() < 1e-9);
          cylinder |= c->radius == p.radius && ends;
        }
      }
      EXPECT_TRUE(sphere_a && sphere_b && cylinder) << segment.name << ": a primitive is not in its link's visuals";
    }
    EXPECT_EQ(link->collision_array.size(), link->visual_array.size()) << segment.name;
  }

  // Fixed frames: base on B, the cameras' optical frames in the head (z forward = the head's x).
  const urdf::JointConstSharedPtr base = urdf->getLink("base")->parent_joint;
  EXPECT_EQ(base->type, urdf::Joint::FIXED);
  EXPECT_EQ(base->parent_link_name, model.joint(model.base_link()).name);
  const urdf::JointConstSharedPtr c0 = urdf->getLink("camera0_optical_frame")->parent_joint;
  EXPECT_EQ(c0->parent_link_name, "head_tilt");
  const Eigen::Isometry3d X_LC0 = FromUrdf(c0->parent_to_joint_origin_transform);
  const control::BodyPoint& camera = model.points()[static_cast<std::size_t>(model.PointIndex("camera"))];
  EXPECT_LT((X_LC0.matrix() - robot_sim::HeadToLeftCamera(camera.p_LP).matrix()).norm(), 1e-12);
  EXPECT_LT((X_LC0.linear().col(2) - Eigen::Vector3d::UnitX()).norm(), 1e-12);
  EXPECT_TRUE(urdf->getLink("camera1_optical_frame"));
  EXPECT_TRUE(urdf->getLink("r_hand_tip"));
}

TEST(RobotDescription, AFixedRigHangsTheOpticalFramesOnTheBase) {
  const control::RobotModel& model = Humanoid();
  calibration::StereoRig rig;
  rig.X_BC0.translation() = Eigen::Vector3d(0.1, 0.03, 1.2);
  rig.X_BC1.translation() = Eigen::Vector3d(0.1, -0.03, 1.2);
  const std::vector<FixedFrame> frames = FixedFrames(model, FixedCameraMount(model, rig));
  int cameras = 0;
  for (const FixedFrame& f : frames) {
    if (f.name == "camera0_optical_frame" || f.name == "camera1_optical_frame") {
      ++cameras;
      EXPECT_EQ(f.parent, "heel_yaw");
    }
  }
  EXPECT_EQ(cameras, 2);
  EXPECT_TRUE(urdf::parseURDF(RobotUrdf(model, frames)));
}

TEST(RobotDescription, AFrameNameALinkAlreadyHasIsLeftOut) {
  control::RobotDescription d;
  d.name = "two_links";
  d.base = "base";
  d.upper_body = "arm";
  auto joint = [](const char* name, const char* parent, control::JointType type, const char* group) {
    control::JointDescription j;
    j.name = name;
    j.parent = parent;
    j.type = type;
    j.axis = Eigen::Vector3d::UnitX();
    j.lower = -1;
    j.upper = 1;
    j.velocity = 1;
    j.group = group;
    return j;
  };
  d.joints = {joint("base", "", control::JointType::kPrismatic, "heel"),
              joint("arm", "base", control::JointType::kRevolute, "arm")};
  d.segments = {{"link", "arm", {control::Primitive::MakeCapsule({Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, 0.3), 0.05})}},
                {"stub", "base", {control::Primitive::MakeSphere({Eigen::Vector3d::Zero(), 0.1})}}};
  d.points = {{"arm", "arm", Eigen::Vector3d(0, 0, 0.3)}, {"tip", "arm", Eigen::Vector3d(0, 0, 0.35)}};
  d.pairs = {{"link", "stub"}};
  const control::RobotModel model(d);
  const std::vector<FixedFrame> frames = FixedFrames(model, std::nullopt);
  ASSERT_EQ(frames.size(), 1u) << "'base' and point 'arm' are links already; only 'tip' is new";
  EXPECT_EQ(frames[0].name, "tip");
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(RobotUrdf(model, frames));
  ASSERT_TRUE(urdf);
  EXPECT_EQ(urdf->getLink("arm")->visual_array.size(), 3u);
  EXPECT_EQ(urdf->getLink("base")->visual_array.size(), 1u);
}

}  // namespace
}  // namespace pointguard::app::view
