#include "pointguard/calibration/sensor_yaml.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>

#include "support/scratch_dir.h"

namespace pointguard::calibration {
namespace {

using pointguard::testing::ScratchDir;

// EuRoC MH_01_easy mav0/cam0/sensor.yaml as the dataset ships it, OpenCV header included.
const std::filesystem::path kEurocCam0Path =
    std::filesystem::path(POINTGUARD_SOURCE_DIR) / "tests/data/euroc_mh01/cam0/sensor.yaml";

std::string EurocCam0Text() {
  std::ifstream in(kEurocCam0Path, std::ios::binary);
  EXPECT_TRUE(in.good()) << "missing test data " << kEurocCam0Path;
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The EuRoC cam0 file with `from` replaced by `to` (exactly one occurrence).
std::string EurocWith(const std::string& from, const std::string& to) {
  std::string text = EurocCam0Text();
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' must occur in the EuRoC text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Reading `text` must throw a message naming the file and matching `message_regex`.
void ExpectRejected(const std::string& text, const std::string& message_regex) {
  ScratchDir dir;
  const auto path = dir.Write("cam0/sensor.yaml", text);
  try {
    ReadSensorYaml(path);
    ADD_FAILURE() << "expected an error matching '" << message_regex << "'";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << "message must name the file: " << what;
    EXPECT_TRUE(std::regex_search(what, std::regex(message_regex)))
        << "message '" << what << "' must match '" << message_regex << "'";
  }
}

CameraSensor ExampleSensor() {
  CameraSensor sensor;
  sensor.camera.width_px = 640;
  sensor.camera.height_px = 480;
  sensor.camera.fu = 536.0732183;
  sensor.camera.fv = 536.0163583;
  sensor.camera.cu = 342.3704821;
  sensor.camera.cv = 235.5368338;
  sensor.camera.distortion = {-0.2652174, -0.04671004, 0.001835231, -0.0003146542};
  sensor.X_BS.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  sensor.X_BS.translation() = Eigen::Vector3d(0.1, -0.02, 1.4);
  sensor.rate_hz = 30;
  sensor.comment = "left: a test camera # with a hash";
  return sensor;
}

TEST(SensorYaml, WriteThenReadGivesTheSameSensor) {
  ScratchDir dir;
  const CameraSensor written = ExampleSensor();
  WriteSensorYaml(dir / "cam0/sensor.yaml", written);
  const CameraSensor read = ReadSensorYaml(dir / "cam0/sensor.yaml");
  EXPECT_EQ(read.camera.width_px, 640);
  EXPECT_EQ(read.camera.height_px, 480);
  EXPECT_EQ(read.camera.fu, written.camera.fu) << "numbers are written with round-trip precision";
  EXPECT_EQ(read.camera.fv, written.camera.fv);
  EXPECT_EQ(read.camera.cu, written.camera.cu);
  EXPECT_EQ(read.camera.cv, written.camera.cv);
  EXPECT_EQ(read.camera.distortion, written.camera.distortion);
  EXPECT_TRUE(read.X_BS.isApprox(written.X_BS, 1e-15));
  EXPECT_EQ(read.rate_hz, 30);
  EXPECT_EQ(read.comment, written.comment);
}

TEST(SensorYaml, ReadsTheRealEurocFileForm) {
  ScratchDir dir;
  const CameraSensor sensor = ReadSensorYaml(dir.Write("sensor.yaml", EurocCam0Text()));
  EXPECT_EQ(sensor.camera.width_px, 752);
  EXPECT_EQ(sensor.camera.height_px, 480);
  EXPECT_DOUBLE_EQ(sensor.camera.fu, 458.654);
  EXPECT_DOUBLE_EQ(sensor.camera.cv, 248.375);
  EXPECT_DOUBLE_EQ(sensor.camera.distortion[3], 1.76187114e-05);
  EXPECT_DOUBLE_EQ(sensor.rate_hz, 20);
  EXPECT_EQ(sensor.comment, "VI-Sensor cam0 (MT9M034)");
  EXPECT_NEAR(sensor.X_BS.translation().x(), -0.0216401454975, 1e-15);
  EXPECT_NEAR(sensor.X_BS.linear()(1, 0), 0.999557249008, 1e-9)
      << "T_BS.data is row-major: element (1, 0) is the fifth value";
  EXPECT_TRUE((sensor.X_BS.linear().transpose() * sensor.X_BS.linear())
                  .isApprox(Eigen::Matrix3d::Identity(), 1e-14))
      << "the 12-digit rotation is projected onto SO(3)";
}

TEST(SensorYaml, StereoRigRoundTripKeepsTheRigInvariant) {
  ScratchDir dir;
  StereoRig rig;
  rig.cam0 = ExampleSensor().camera;
  rig.cam1 = rig.cam0;
  rig.cam1.cu += 3.5;
  rig.X_BC0 = ExampleSensor().X_BS;
  Eigen::Isometry3d X_C0C1 = Eigen::Isometry3d::Identity();
  X_C0C1.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()).toRotationMatrix();
  X_C0C1.translation() = Eigen::Vector3d(0.12, 0.001, -0.002);
  rig.X_BC1 = rig.X_BC0 * X_C0C1;
  rig.rate_hz = 20;
  WriteStereoRig(dir / "cam0/sensor.yaml", dir / "cam1/sensor.yaml", rig);
  const StereoRig read = ReadStereoRig(dir / "cam0/sensor.yaml", dir / "cam1/sensor.yaml");
  EXPECT_TRUE(read.X_C0C1().isApprox(X_C0C1, 1e-12));
  EXPECT_NEAR(read.BaselineM(), X_C0C1.translation().norm(), 1e-14);
  EXPECT_EQ(read.cam1.cu, rig.cam1.cu);
  EXPECT_EQ(read.rate_hz, 20);
}

// A cam1/sensor.yaml equal to cam0's was accepted, and detection then read 0 %.
TEST(SensorYaml, StereoRigWithoutABaselineIsRejectedNamingBothFiles) {
  ScratchDir dir;
  StereoRig rig;
  rig.cam0 = ExampleSensor().camera;
  rig.cam1 = rig.cam0;
  rig.X_BC0 = ExampleSensor().X_BS;
  rig.X_BC1 = rig.X_BC0;
  const auto cam0 = dir / "cam0/sensor.yaml";
  const auto cam1 = dir / "cam1/sensor.yaml";
  WriteStereoRig(cam0, cam1, rig);
  try {
    ReadStereoRig(cam0, cam1);
    ADD_FAILURE() << "a zero baseline must be rejected";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(cam1.string() + ": T_BS: baseline |t_C0C1| to " + cam0.string() +
                                         " is 0 m, under 0.001 m"),
              std::string::npos)
        << e.what();
  }
  rig.X_BC1 = rig.X_BC0 * Eigen::Translation3d(0, 0.0009, 0);
  WriteStereoRig(cam0, cam1, rig);
  EXPECT_THROW(ReadStereoRig(cam0, cam1), std::runtime_error) << "0.9 mm";
  rig.X_BC1 = rig.X_BC0 * Eigen::Translation3d(0, 0.0011, 0);
  WriteStereoRig(cam0, cam1, rig);
  EXPECT_NEAR(ReadStereoRig(cam0, cam1).BaselineM(), 0.0011, 1e-12);
}

TEST(SensorYaml, MissingFieldIsNamed) {
  ExpectRejected(EurocWith("intrinsics: [458.654, 457.296, 367.215, 248.375] #fu, fv, cu, cv\n", ""),
                 "intrinsics: missing");
  ExpectRejected(EurocWith("  rows: 4\n", ""), "T_BS.rows: missing");
}

TEST(SensorYaml, WrongMatrixSizeIsNamed) {
  ExpectRejected(EurocWith("rows: 4", "rows: 3"), "T_BS: 3x4 matrix, expected 4x4");
  ExpectRejected(EurocWith(" 0.0, 0.0, 0.0, 1.0]", " 0.0, 0.0, 0.0]"),
                 "T_BS.data: 15 values, expected 16");
  ExpectRejected(EurocWith("[752, 480]", "[752]"), "resolution: 1 values, expected 2");
  ExpectRejected(EurocWith("1.76187114e-05]", "1.76187114e-05, 0.0]"),
                 "distortion_coefficients: 5 values, expected 4");
}

TEST(SensorYaml, NonFiniteValueIsNamed) {
  ExpectRejected(EurocWith("457.296", ".nan"), "intrinsics\\[1\\]: '.nan' is not finite");
  ExpectRejected(EurocWith("-0.064676986768", ".inf"), "T_BS.data\\[7\\]: '.inf' is not finite");
  ExpectRejected(EurocWith("0.07395907", "seven"), "distortion_coefficients\\[1\\]: 'seven' is not a number");
}

TEST(SensorYaml, NonRigidTransformIsNamed) {
  ExpectRejected(EurocWith("0.0148655429818, -0.999880929698", "0.0297310859636, -1.999761859396"),
                 "T_BS: not a rigid transform");
  ExpectRejected(EurocWith(" 0.0, 0.0, 0.0, 1.0]", " 0.0, 0.0, 0.0, 2.0]"),
                 "T_BS: not a rigid transform");
  // A reflection is orthogonal but not a rotation.
  ExpectRejected(EurocWith("0.0148655429818, -0.999880929698, 0.00414029679422,",
                           "-0.0148655429818, 0.999880929698, -0.00414029679422,"),
                 "T_BS: not a rigid transform");
}

TEST(SensorYaml, UnsupportedModelsAndBadIntrinsicsAreNamed) {
  ExpectRejected(EurocWith("distortion_model: radial-tangential", "distortion_model: equidistant"),
                 "distortion_model: 'equidistant', expected 'radial-tangential'");
  ExpectRejected(EurocWith("camera_model: pinhole", "camera_model: omni"),
                 "camera_model: 'omni', expected 'pinhole'");
  ExpectRejected(EurocWith("458.654", "-458.654"), "intrinsics\\[0\\]: -458.654 is not a positive focal length");
  ExpectRejected(EurocWith("[752, 480]", "[752, 0]"), "resolution\\[1\\]: 0 is not a positive pixel count");
  ExpectRejected(EurocWith("sensor_type: camera", "sensor_type: imu"), "sensor_type: 'imu', expected 'camera'");
}

TEST(SensorYaml, UnreadableAndUnparsableFilesAreNamed) {
  ScratchDir dir;
  EXPECT_THROW(
      {
        try {
          ReadSensorYaml(dir / "absent/sensor.yaml");
        } catch (const std::runtime_error& e) {
          EXPECT_NE(std::string(e.what()).find("absent/sensor.yaml"), std::string::npos) << e.what();
          throw;
        }
      },
      std::runtime_error);
  ExpectRejected("intrinsics: [1, 2\nresolution: {", "not valid YAML");
}

}  // namespace
}  // namespace pointguard::calibration
