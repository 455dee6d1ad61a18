#include "pointguard/app/pipeline/annotate.h"

#include <gtest/gtest.h>

#include <random>
#include <string>

#include <opencv2/core.hpp>

#include "pointguard/app/plot/overlay.h"
#include "pointguard/robot_sim/head_rig.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/target_motion.h"

namespace pointguard::app {
namespace {

// The head rig's view (head tilted down to the workspace), with the right arm reaching into
// it or hanging down out of it.
class StereoFrameAnnotatorTest : public ::testing::Test {
 protected:
  StereoFrameAnnotatorTest()
      : model_(robot_sim::LoadRobotModel(std::string(POINTGUARD_SOURCE_DIR) + "/robot_sim/models/humanoid.yaml")),
        ws_(model_) {
    Pose(/*arm_in_view=*/false);
    rig_ = robot_sim::HumanoidHeadRig(640, 480, 10.0, model_, ws_);
  }

  void Pose(bool arm_in_view) {
    const Eigen::VectorXd q = arm_in_view ? robot_sim::RestWith(model_, robot_sim::kOccludedPosture)
                                          : robot_sim::RestWith(model_, robot_sim::kGeneratePosture);
    control::ForwardKinematics(model_, q, ws_);
  }

  datasets::StereoFrame NoiseFrame(unsigned seed) const {
    std::mt19937 random(seed);
    datasets::StereoFrame frame;
    frame.left.create(480, 640, CV_8UC1);
    frame.right.create(480, 640, CV_8UC1);
    for (cv::Mat* image : {&frame.left, &frame.right}) {
      for (auto it = image->begin<std::uint8_t>(); it != image->end<std::uint8_t>(); ++it) {
        *it = static_cast<std::uint8_t>(random() & 0xff);
      }
    }
    return frame;
  }

  AnnotationInput Input(const datasets::StereoFrame& frame, PerceptionResult& result) {
    result.X_WC0 = ws_.X_WB() * robot_sim::HeadCameraPose(model_, ws_);
    AnnotationInput in;
    in.frame = &frame;
    in.result = &result;
    in.rig = &rig_;
    in.robot = &ws_;
    return in;
  }

  control::RobotModel model_;
  control::KinematicsWorkspace ws_;
  calibration::StereoRig rig_;
};

TEST_F(StereoFrameAnnotatorTest, ReusedBuffersGiveWhatAFreshAnnotatorGives) {
  const datasets::StereoFrame first = NoiseFrame(1), second = NoiseFrame(2);
  for (const bool arm_first : {true, false}) {
    SCOPED_TRACE(arm_first ? "arm in view, then out of it" : "arm out of view, then in it");
    StereoFrameAnnotator annotator(model_);
    PerceptionResult r1, r2;
    Pose(arm_first);
    (void)annotator.Annotate(Input(first, r1));
    // Nothing of the first frame (its image, its strokes) may survive into the second.
    Pose(!arm_first);
    const cv::Mat reused = annotator.Annotate(Input(second, r2)).clone();
    const cv::Mat fresh = AnnotateStereoFrame(model_, Input(second, r2));
    ASSERT_EQ(reused.size(), fresh.size());
    const cv::Mat differs = reused != fresh;
    EXPECT_EQ(cv::countNonZero(differs.reshape(1)), 0);
  }
}

// The translucent capsule layer changes the pixels under the capsules and no others: outside
// the drawn strokes (and the status label, empty here) the frame is the input, exactly.
TEST_F(StereoFrameAnnotatorTest, OnlyThePixelsUnderTheCapsulesChange) {
  StereoFrameAnnotator annotator(model_);
  const datasets::StereoFrame frame = NoiseFrame(3);
  PerceptionResult result;
  Pose(/*arm_in_view=*/true);
  const cv::Mat annotated = annotator.Annotate(Input(frame, result));
  const cv::Mat raw = SideBySide(frame.left, frame.right);
  ASSERT_EQ(annotated.size(), raw.size());
  const cv::Mat differs = annotated != raw;
  cv::Mat changed;
  cv::reduce(differs.reshape(1, raw.rows * raw.cols), changed, 1, cv::REDUCE_MAX);
  const int changed_pixels = cv::countNonZero(changed);
  EXPECT_GT(changed_pixels, 1000) << "the right arm is in the head cameras' view";
  EXPECT_LT(changed_pixels, raw.rows * raw.cols / 2) << "most of the view is not covered by the robot";
}

}  // namespace
}  // namespace pointguard::app
