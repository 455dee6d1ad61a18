// `pointguard calibrate` end to end through the built binary: outputs on OpenCV's stereo set,
// --make-board, and each bad input with its message and a non-zero exit code.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/calibration/board.h"
#include "pointguard/calibration/camera_info.h"
#include "pointguard/calibration/sensor_yaml.h"
#include "support/scratch_dir.h"

namespace pointguard::calibration {
namespace {

using pointguard::testing::ScratchDir;

const std::string kData = "/usr/share/doc/opencv-doc/examples/data";

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CliRun Calibrate(const std::string& args) {
  const std::string command =
      std::string(POINTGUARD_BINARY_DIR) + "/bin/pointguard calibrate " + args + " 2>&1";
  CliRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

std::string Quote(const std::string& s) { return "'" + s + "'"; }

void ExpectFailure(const CliRun& run, const std::string& message) {
  EXPECT_EQ(run.exit_code, 1) << "bad input must exit with 1; output:\n" << run.output;
  EXPECT_NE(run.output.find("pointguard calibrate: error: "), std::string::npos) << run.output;
  EXPECT_NE(run.output.find(message), std::string::npos)
      << "expected '" << message << "' in:\n" << run.output;
}

TEST(CalibrateCli, OpenCvStereoSetWritesEveryOutput) {
  ScratchDir dir;
  const CliRun run = Calibrate("--left " + Quote(kData + "/left[0-9]*.jpg") + " --right " +
                            Quote(kData + "/right[0-9]*.jpg") +
                            " --chessboard 9x6 --square 1 --save-corners --out " + dir.path().string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::ifstream json_file(dir / "calibration.json");
  const nlohmann::json report = nlohmann::json::parse(json_file);
  EXPECT_LE(report.at("rms_px").get<double>(), 0.45);
  EXPECT_LT(report.at("rectified_epipolar_px").get<double>(), 0.445);
  EXPECT_NEAR(report.at("baseline").get<double>(), 3.34, 0.0334);
  EXPECT_EQ(report.at("views_used").get<int>(), 13);
  EXPECT_TRUE(report.at("views_dropped").is_array());
  ASSERT_EQ(report.at("views").size(), 13u);
  const StereoRig rig = ReadStereoRig(dir / "cam0/sensor.yaml", dir / "cam1/sensor.yaml");
  EXPECT_TRUE(rig.X_BC0.isApprox(Eigen::Isometry3d::Identity())) << "B = cam0";
  EXPECT_NEAR(rig.BaselineM(), report.at("baseline").get<double>(), 1e-12);
  const CameraInfo right = ReadCameraInfoYaml(dir / "cam1/camera_info.yaml");
  EXPECT_EQ(right.camera_name, "stereo/right");
  EXPECT_NEAR(right.P(0, 3), -right.P(0, 0) * rig.BaselineM(), 1e-6);
  EXPECT_TRUE(std::filesystem::exists(dir / "corners/cam0/left01.png"));
  EXPECT_TRUE(std::filesystem::exists(dir / "corners/cam1/right14.png"));
}

TEST(CalibrateCli, MakeBoardWritesADetectablePrintAndItsBoardFile) {
  ScratchDir dir;
  dir.Write("grid.yaml", "board: aprilgrid\ntag_family: tag36h11\ncols: 5\nrows: 4\n"
                         "tag_size: 0.03\nspacing: 0.009\n");
  const CliRun run = Calibrate("--make-board --aprilgrid " + (dir / "grid.yaml").string() +
                            " --dpi 150 --out " + (dir / "print").string());
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const CalibrationBoard board = CalibrationBoard::ReadYaml(dir / "print/board.yaml");
  const cv::Mat image = cv::imread((dir / "print/board.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty());
  const double px_per_m = 150 / 0.0254;
  EXPECT_NEAR(image.cols, (5 * 0.039 - 0.009 + 2 * 0.009) * px_per_m, 1.0) << "printed at 150 dpi";
  cv::Mat framed;
  cv::copyMakeBorder(image, framed, 10, 10, 10, 10, cv::BORDER_CONSTANT, cv::Scalar(128));
  BoardDetector detector(board);
  EXPECT_EQ(detector.Detect(framed).point_ids.size(), 80u) << "all 20 tags of the print";

  const CliRun chess = Calibrate("--make-board --chessboard 9x6 --square 0.025 --out " + (dir / "chess").string());
  ASSERT_EQ(chess.exit_code, 0) << chess.output;
  EXPECT_EQ(CalibrationBoard::ReadYaml(dir / "chess/board.yaml").points().size(), 54u);
}

TEST(CalibrateCli, NoBoardInAnyViewIsAnError) {
  ScratchDir dir;
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  for (const char* name : {"l1.png", "l2.png", "r1.png", "r2.png"}) {
    cv::imwrite((dir / name).string(), blank);
  }
  ExpectFailure(Calibrate("--left " + Quote((dir / "l*.png").string()) + " --right " +
                          Quote((dir / "r*.png").string()) + " --chessboard 9x6 --square 1 --out " +
                          (dir / "out").string()),
                "no chessboard 9x6, square 1 found in both images of any of the 2 pairs");
}

TEST(CalibrateCli, LeftAndRightCountsMustMatch) {
  ScratchDir dir;
  ExpectFailure(Calibrate("--left " + Quote(kData + "/left0*.jpg") + " --right " +
                          Quote(kData + "/right1*.jpg") + " --chessboard 9x6 --square 1 --out " +
                          dir.path().string()),
                "matches 9 images but --right");
}

// The same images for left and right wrote a calibration with baseline 0, which reading
// sensor.yaml then refused: refused here, and nothing is written.
TEST(CalibrateCli, OneCamerasImagesForBothSidesAreRefused) {
  ScratchDir dir;
  ExpectFailure(Calibrate("--left " + Quote(kData + "/left0*.jpg") + " --right " + Quote(kData + "/left0*.jpg") +
                          " --chessboard 9x6 --square 1 --out " + (dir / "same").string()),
                "left01.jpg twice; a stereo pair needs one image from each camera");
  std::filesystem::create_directories(dir / "copies");
  for (int i = 1; i <= 9; ++i) {
    const std::string name = "left0" + std::to_string(i) + ".jpg";
    if (!std::filesystem::exists(kData + "/" + name)) continue;
    std::filesystem::copy_file(kData + "/" + name, dir / "copies" / ("r" + name));
  }
  ExpectFailure(Calibrate("--left " + Quote(kData + "/left0*.jpg") + " --right " +
                          Quote((dir / "copies/rleft0*.jpg").string()) + " --chessboard 9x6 --square 1 --out " +
                          (dir / "out").string()),
                "the two cameras are at one place; are the left and right images copies of one camera's? Nothing written");
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "cam1" / "sensor.yaml"));
}

TEST(CalibrateCli, ImageSizesMustMatch) {
  ScratchDir dir;
  const cv::Mat left = cv::imread(kData + "/left01.jpg");
  cv::Mat right;
  cv::resize(cv::imread(kData + "/right01.jpg"), right, cv::Size(320, 240));
  cv::imwrite((dir / "left01.png").string(), left);
  cv::imwrite((dir / "right01.png").string(), right);
  ExpectFailure(Calibrate("--left " + (dir / "left01.png").string() + " --right " +
                          (dir / "right01.png").string() + " --chessboard 9x6 --square 1 --out " +
                          (dir / "out").string()),
                "right01.png: image size 320x240 differs from 640x480");
}

TEST(CalibrateCli, TooFewUsableViewsIsAnError) {
  ScratchDir dir;
  ExpectFailure(Calibrate("--left " + Quote(kData + "/left0[1-3].jpg") + " --right " +
                          Quote(kData + "/right0[1-3].jpg") + " --chessboard 9x6 --square 1 --out " +
                          dir.path().string()),
                "only 3 usable pairs (board found in both images), need at least 6");
}

TEST(CalibrateCli, UnreadableImageIsNamed) {
  ScratchDir dir;
  dir.Write("left01.jpg", "this is not a JPEG");
  ExpectFailure(Calibrate("--left " + (dir / "left01.jpg").string() + " --right " + kData +
                          "/right01.jpg --chessboard 9x6 --square 1 --out " + (dir / "out").string()),
                "left01.jpg: cannot read the image");
  ExpectFailure(Calibrate("--left " + Quote((dir / "absent*.png").string()) + " --right " +
                          Quote((dir / "absent*.png").string()) + " --chessboard 9x6 --square 1 --out " +
                          (dir / "out").string()),
                "absent*.png': no file matches");
}

TEST(CalibrateCli, MalformedBoardOptionsAreNamed) {
  ScratchDir dir;
  ExpectFailure(Calibrate("--make-board --chessboard 9by6 --square 1 --out " + dir.path().string()),
                "--chessboard: '9by6' is not COLSxROWS");
  ExpectFailure(Calibrate("--make-board --chessboard 9x6 --out " + dir.path().string()),
                "--square: the chessboard needs a positive square size");
  ExpectFailure(Calibrate("--make-board --aprilgrid " + (dir / "none.yaml").string() + " --out " +
                          dir.path().string()),
                "none.yaml: cannot open for reading");
}

// --dpi 1e7 made OpenCV fail to allocate 10^16 bytes: the size is refused before rendering.
TEST(CalibrateCli, MakeBoardRefusesAPrintTooLargeToRender) {
  ScratchDir dir;
  const std::string out = " --out " + (dir / "print").string();
  const CliRun huge = Calibrate("--make-board --chessboard 9x6 --square 0.025 --dpi 1e7" + out);
  ExpectFailure(huge, "--dpi 10000000 with --square 0.025: the board image would be 11811023");  // float points
  ExpectFailure(huge, "x88582677 px, more than 30000 a side; are the sizes in metres?");
  ExpectFailure(Calibrate("--make-board --chessboard 9x6 --square 50" + out),
                "--dpi 300 with --square 50: the board image would be 7086614x5314961 px");
  ExpectFailure(Calibrate("--make-board --chessboard 9x6 --square 0.025 --dpi 2541" + out),
                "the board image would be 30012x22509 px");  // just over the bound
  std::ofstream(dir / "grid.yaml") << "board: aprilgrid\ntag_family: tag36h11\ncols: 6\nrows: 6\n"
                                      "tag_size: 40\nspacing: 12\n";  // millimetres
  ExpectFailure(Calibrate("--make-board --aprilgrid " + (dir / "grid.yaml").string() + out),
                "--dpi 300 with " + (dir / "grid.yaml").string() +
                    " (aprilgrid tag36h11 6x6, tag 40, spacing 12): the board image would be 3826772x3826772 px");
  EXPECT_FALSE(std::filesystem::exists(dir / "print" / "board.png"));
}

// A corner count past int printed only "error: stoi"; the option and its value are named.
TEST(CalibrateCli, ChessboardCornerCountsOutOfRangeAreNamed) {
  ScratchDir dir;
  const std::string out = " --square 0.025 --out " + dir.path().string();
  ExpectFailure(Calibrate("--left " + Quote(kData + "/left01.jpg") + " --right " + Quote(kData + "/right01.jpg") +
                          " --chessboard 99999999999x6" + out),
                "--chessboard: '99999999999x6': 99999999999 inner corners across is not in 2..100");
  ExpectFailure(Calibrate("--make-board --chessboard 9x101" + out),
                "--chessboard: '9x101': 101 inner corners down is not in 2..100");
  ExpectFailure(Calibrate("--make-board --chessboard 1x6" + out),
                "--chessboard: '1x6': 1 inner corners across is not in 2..100");
}

}  // namespace
}  // namespace pointguard::calibration
