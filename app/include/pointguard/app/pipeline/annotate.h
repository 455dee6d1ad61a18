#pragma once
// One frame of the annotated stereo video: both eyes side by side with the robot's capsules
// projected (where the body is, as the controller models it), the AprilTag detections
// (green outlines), the tracked targets (orange discs), the gaze lines from the cameras to
// the goals (purple while the occlusion-avoidance capsule is on) and a status line.
#include <array>
#include <string>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include "pointguard/app/pipeline/perception_stage.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/control/robot_model.h"

namespace pointguard::app {

struct AnnotationInput {
  const datasets::StereoFrame* frame = nullptr;
  const PerceptionResult* result = nullptr;
  const calibration::StereoRig* rig = nullptr;        // the detector's rig (for C0 -> C1)
  const control::KinematicsWorkspace* robot = nullptr;  // the robot at capture
  std::array<bool, 2> gaze_on{};                      // the capsules' state at capture
  std::array<bool, 2> hidden{};                       // sim: the robot hides target i
  std::string status;                                 // the status line
};

cv::Mat AnnotateStereoFrame(const control::RobotModel& model, const AnnotationInput& input);

// The same, composing every frame into buffers it keeps: a video of 640x480 pairs then
// copies and blends only the pixels the capsules cover, not three full frames each time.
class StereoFrameAnnotator {
 public:
  explicit StereoFrameAnnotator(const control::RobotModel& model) : model_(model) {}
  // The annotated frame; valid until the next call.
  const cv::Mat& Annotate(const AnnotationInput& input);

 private:
  const control::RobotModel& model_;
  cv::Mat image_;
  cv::Mat layer_;  // the translucent capsules, meaningful inside the drawn rectangles only
};

}  // namespace pointguard::app
