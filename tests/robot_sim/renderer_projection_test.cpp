// Projection consistency (issue acceptance): libapriltag, run with its default settings on
// the renderer's clean images, finds every tag within 0.3 px (median) of the renderer's
// ground-truth corners, over 100 stereo frames with the tags 0.4-1.2 m from the cameras.
// This ties the renderer, the camera model (with distortion) and the ground truth together.
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "pointguard/robot_sim/head_rig.h"
#include "pointguard/robot_sim/stereo_renderer.h"

namespace pointguard::robot_sim {
namespace {

// libapriltag's pixel coordinates put pixel centres at +0.5 (its quad fit adds half a pixel
// to the integer sample positions), OpenCV's and CameraModel's at integers: the same image
// point is (u + 0.5, v + 0.5) in libapriltag. Measured here, not assumed: without the shift
// the median error is ~0.7 px with both components ~+0.5.
constexpr double kAprilTagPixelOffset = 0.5;

struct Detection {
  int id;
  std::array<Eigen::Vector2d, 4> corners_px;  // OpenCV convention
};

// libapriltag with apriltag_detector_create()'s defaults (decimation 2, refine_edges).
class Detector {
 public:
  Detector() : family_(tag36h11_create()), detector_(apriltag_detector_create()) {
    apriltag_detector_add_family(detector_, family_);
  }
  ~Detector() {
    apriltag_detector_destroy(detector_);
    tag36h11_destroy(family_);
  }
  Detector(const Detector&) = delete;
  Detector& operator=(const Detector&) = delete;

  std::vector<Detection> Detect(const cv::Mat& grey) {
    image_u8_t image{grey.cols, grey.rows, static_cast<int32_t>(grey.step), grey.data};
    zarray_t* found = apriltag_detector_detect(detector_, &image);
    std::vector<Detection> detections;
    for (int i = 0; i < zarray_size(found); ++i) {
      apriltag_detection_t* d = nullptr;
      zarray_get(found, i, &d);
      Detection detection{d->id, {}};
      for (std::size_t k = 0; k < 4; ++k) {
        detection.corners_px[k] = Eigen::Vector2d(d->p[k][0], d->p[k][1]) -
                                  Eigen::Vector2d::Constant(kAprilTagPixelOffset);
      }
      detections.push_back(detection);
    }
    apriltag_detections_destroy(found);
    return detections;
  }

 private:
  apriltag_family_t* family_;
  apriltag_detector_t* detector_;
};

double Percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * static_cast<double>(values.size() - 1))];
}

TEST(RendererProjection, AprilTagCornersAgreeWithGroundTruthWithinAThirdOfAPixel) {
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();  // head link: level, 1.15 m up
  X_BL.translation() = Eigen::Vector3d(0, 0, 1.15);
  const calibration::StereoRig rig = HumanoidHeadRig(640, 480, 10, X_BL, Eigen::Vector3d(0.09, 0, 0.04));
  StereoRenderer renderer(rig, RenderSettings{}, MakeBackground(DefaultBackgroundPhoto(), 7));
  Detector detector;

  std::mt19937_64 random(42);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  constexpr int kFrames = 100;
  std::vector<double> errors;
  int expected = 0, detected = 0;
  for (int f = 0; f < kFrames; ++f) {
    // Depth sweeps 0.4 -> 1.2 m; the tag wanders over the central image and tilts up to
    // ~35 deg about a random axis.
    const double depth = 0.4 + 0.8 * f / (kFrames - 1);
    const Eigen::Vector3d p_C0T(0.25 * depth * uniform(random) + 0.0325, 0.2 * depth * uniform(random), depth);
    const Eigen::Vector3d axis = Eigen::Vector3d(uniform(random), uniform(random), 0.3 * uniform(random)).normalized();
    Eigen::Isometry3d X_C0T = Eigen::Isometry3d::Identity();
    X_C0T.linear() = Eigen::AngleAxisd(0.6 * std::abs(uniform(random)), axis).toRotationMatrix() *
                     Eigen::AngleAxisd(3.2 * uniform(random), Eigen::Vector3d::UnitZ()).toRotationMatrix();
    X_C0T.translation() = p_C0T;
    Scene scene;
    scene.targets.push_back({f % 20, rig.X_BC0 * X_C0T});
    const StereoView view = renderer.Render(scene, static_cast<std::uint64_t>(f));
    for (const CameraView* camera : {&view.left, &view.right}) {
      const TargetView& truth = camera->targets[0];
      if (truth.visibility != datasets::Visibility::kVisible) continue;
      ++expected;
      for (const Detection& d : detector.Detect(camera->image)) {
        ASSERT_EQ(d.id, truth.id) << "frame " << f << ": a tag that is not in the scene";
        ++detected;
        for (std::size_t k = 0; k < 4; ++k) {
          const double error = (d.corners_px[k] - truth.corners_px[k]).norm();
          EXPECT_LT(error, 1.5) << "frame " << f << " corner " << k
                                << ": a wrong corner order or a gross error";
          errors.push_back(error);
        }
      }
    }
  }
  EXPECT_GE(expected, 190) << "nearly all tags should be in view of both cameras";
  EXPECT_EQ(detected, expected) << "libapriltag should find every fully visible clean tag";
  ASSERT_FALSE(errors.empty());
  const double median = Percentile(errors, 0.5);
  RecordProperty("median_corner_error_px", std::to_string(median));
  std::printf("corner error over %zu corners: median %.3f px, 95%% %.3f px, max %.3f px\n",
              errors.size(), median, Percentile(errors, 0.95), Percentile(errors, 1.0));
  EXPECT_LT(median, 0.3) << "median distance between libapriltag's and the true corners";
}

}  // namespace
}  // namespace pointguard::robot_sim
