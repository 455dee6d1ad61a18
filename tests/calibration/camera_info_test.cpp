#include "pointguard/calibration/camera_info.h"

#include <gtest/gtest.h>

#include "support/scratch_dir.h"

namespace pointguard::calibration {
namespace {

using pointguard::testing::ScratchDir;

// A left camera_info as ROS's camera_calibration (cameracalibrator.py) writes it.
constexpr const char* kRosLeft = R"(image_width: 640
image_height: 480
camera_name: narrow_stereo/left
camera_matrix:
  rows: 3
  cols: 3
  data: [534.8, 0, 335.9, 0, 534.5, 240.2, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.27, 0.03, 0.001, -0.0003, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [520.1, 0, 320.5, 0, 0, 520.1, 241.0, 0, 0, 0, 1, 0]
)";

StereoRig ExampleRig() {
  StereoRig rig;
  for (CameraModel* camera : {&rig.cam0, &rig.cam1}) {
    camera->width_px = 640;
    camera->height_px = 480;
    camera->fu = 530.5;
    camera->fv = 531.25;
    camera->cu = 321.75;
    camera->cv = 239.5;
    camera->distortion = {-0.2, 0.05, 0.001, -0.002};
  }
  rig.cam1.cu = 318.0;
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.linear() = Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X_C0C1.translation() = Eigen::Vector3d(0.1, 0.002, 0.001);
  rig.X_BC1 = X_C0C1;
  return rig;
}

TEST(CameraInfo, StereoPairWritesAndReadsBack) {
  ScratchDir dir;
  const StereoRig rig = ExampleRig();
  const StereoRectification rectification = RectifyStereo(rig);
  const auto infos = MakeStereoCameraInfo(rig, rectification, "pointguard/left", "pointguard/right");
  WriteCameraInfoYaml(dir / "left.yaml", infos[0]);
  WriteCameraInfoYaml(dir / "right.yaml", infos[1]);
  const CameraInfo left = ReadCameraInfoYaml(dir / "left.yaml");
  const CameraInfo right = ReadCameraInfoYaml(dir / "right.yaml");
  EXPECT_EQ(left.camera_name, "pointguard/left");
  EXPECT_EQ(right.image_width, 640);
  EXPECT_EQ(left.distortion_model, "plumb_bob");
  ASSERT_EQ(left.D.size(), 5u) << "plumb_bob has five coefficients, k3 = 0";
  EXPECT_EQ(left.D[4], 0.0);
  EXPECT_EQ(cv::norm(left.K - infos[0].K), 0.0) << "numbers are written with round-trip precision";
  EXPECT_EQ(cv::norm(right.R - infos[1].R), 0.0);
  EXPECT_EQ(cv::norm(right.P - infos[1].P), 0.0);
  // ROS convention: Tx = P(0, 3) = -f * baseline for the right camera, 0 for the left.
  EXPECT_EQ(left.P(0, 3), 0.0);
  EXPECT_NEAR(right.P(0, 3), -right.P(0, 0) * rig.BaselineM(), 1e-9);
  const CameraModel camera = ToCameraModel(right, "right.yaml");
  EXPECT_EQ(camera.cu, 318.0);
  EXPECT_EQ(camera.distortion, rig.cam1.distortion);
}

TEST(CameraInfo, ReadsTheRosCalibratorForm) {
  ScratchDir dir;
  const CameraInfo info = ReadCameraInfoYaml(dir.Write("left.yaml", kRosLeft));
  EXPECT_EQ(info.camera_name, "narrow_stereo/left");
  EXPECT_DOUBLE_EQ(info.K(1, 2), 240.2);
  EXPECT_DOUBLE_EQ(info.P(1, 1), 520.1);
  EXPECT_DOUBLE_EQ(ToCameraModel(info, "left.yaml").distortion[0], -0.27);
}

// kRosLeft with `from` replaced by `to`, read; the error must name the file and `expected`.
void ExpectRejected(const std::string& from, const std::string& to, const std::string& expected) {
  ScratchDir dir;
  std::string text = kRosLeft;
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const auto path = dir.Write("camera.yaml", text);
  try {
    ReadCameraInfoYaml(path);
    ADD_FAILURE() << "expected an error containing '" << expected << "'";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string() + ": " + expected), std::string::npos)
        << "'" << e.what() << "' must contain '" << expected << "'";
  }
}

TEST(CameraInfo, MalformedFilesNameTheField) {
  ExpectRejected("camera_name: narrow_stereo/left\n", "", "camera_name: missing");
  ExpectRejected("image_height: 480", "image_height: -480", "image_height: -480 is not positive");
  ExpectRejected("  cols: 4\n", "  cols: 3\n", "projection_matrix: 3x3 matrix, expected 3x4");
  ExpectRejected("0, 0, 1, 0]", "0, 1, 0]", "projection_matrix.data: 11 values, expected 12");
  ExpectRejected("534.5", ".nan", "camera_matrix.data[4]: '.nan' is not finite");
  ExpectRejected("data: [1, 0, 0, 0, 1, 0, 0, 0, 1]", "data: [2, 0, 0, 0, 1, 0, 0, 0, 1]",
                 "rectification_matrix: not a rotation");
}

TEST(CameraInfo, ModelsOutsideRadialTangentialAreRejected) {
  CameraInfo info;
  info.D = {0.1, 0.01, 0, 0, 0.002};
  EXPECT_THROW(ToCameraModel(info, "x.yaml"), std::runtime_error) << "k3 != 0 has no place in the model";
  info.D = {0.1, 0.01, 0, 0, 0};
  info.distortion_model = "equidistant";
  EXPECT_THROW(ToCameraModel(info, "x.yaml"), std::runtime_error);
}

}  // namespace
}  // namespace pointguard::calibration
