#include "pointguard/perception/frame_source.h"

#include <gtest/gtest.h>

#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "support/scratch_dir.h"

namespace pointguard::perception {
namespace {

using pointguard::testing::ScratchDir;

calibration::StereoRig Rig(int width, int height, double rate_hz = 10) {
  calibration::StereoRig rig;
  for (calibration::CameraModel* cam : {&rig.cam0, &rig.cam1}) {
    cam->width_px = width;
    cam->height_px = height;
    cam->fu = cam->fv = 300;
    cam->cu = width / 2.0;
    cam->cv = height / 2.0;
  }
  rig.X_BC1.translation() = Eigen::Vector3d(0.065, 0, 0);
  rig.rate_hz = rate_hz;
  return rig;
}

// A frame whose brightness encodes its number, so the order can be checked after MJPEG.
cv::Mat NumberedFrame(cv::Size size, int k, int base) {
  return cv::Mat(size, CV_8UC1, cv::Scalar(base + 10 * k));
}

void WriteVideo(const std::filesystem::path& path, cv::Size size, int frames, int base) {
  cv::VideoWriter writer(path.string(), cv::CAP_FFMPEG,
                         cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, size, true);
  ASSERT_TRUE(writer.isOpened()) << "cannot write " << path;
  for (int k = 0; k < frames; ++k) {
    cv::Mat bgr;
    cv::cvtColor(NumberedFrame(size, k, base), bgr, cv::COLOR_GRAY2BGR);
    writer.write(bgr);
  }
}

TEST(CameraFrameSource, TwoVideoFilesGiveTimestampedGreyStereoFrames) {
  ScratchDir dir;
  WriteVideo(dir / "left.avi", {160, 120}, 5, 20);
  WriteVideo(dir / "right.avi", {160, 120}, 5, 25);
  CameraSourceSettings settings;
  ParseCameraSpec((dir / "left.avi").string() + "," + (dir / "right.avi").string(), settings);
  settings.rig = Rig(160, 120);
  CameraFrameSource source(settings);
  datasets::StereoFrame frame;
  for (int k = 0; k < 5; ++k) {
    ASSERT_EQ(source.Next(frame), FrameStatus::kFrame) << "frame " << k << ": " << source.last_error();
    EXPECT_EQ(frame.left.type(), CV_8UC1);
    EXPECT_EQ(frame.left.size(), cv::Size(160, 120));
    EXPECT_EQ(frame.index, static_cast<std::size_t>(k));
    EXPECT_EQ(frame.t_ns, k * 100'000'000LL) << "recordings are stamped by frame index / rate";
    EXPECT_NEAR(cv::mean(frame.left)[0], 20 + 10 * k, 3);
    EXPECT_NEAR(cv::mean(frame.right)[0], 25 + 10 * k, 3);
  }
  EXPECT_EQ(source.Next(frame), FrameStatus::kEnd);
  EXPECT_TRUE(source.last_error().empty()) << "both recordings ending together is a normal end";
  EXPECT_EQ(source.delivered(), 5u);
  EXPECT_EQ(source.dropped(), 0u);
}

TEST(CameraFrameSource, SideBySideCameraIsSplitInHalf) {
  ScratchDir dir;
  {
    cv::VideoWriter writer((dir / "sbs.avi").string(), cv::CAP_FFMPEG,
                           cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10, {320, 120}, true);
    ASSERT_TRUE(writer.isOpened());
    cv::Mat image(120, 320, CV_8UC3, cv::Scalar(40, 40, 40));
    image(cv::Rect(160, 0, 160, 120)).setTo(cv::Scalar(200, 200, 200));
    for (int k = 0; k < 3; ++k) writer.write(image);
  }
  CameraSourceSettings settings;
  ParseCameraSpec("sbs:" + (dir / "sbs.avi").string(), settings);
  EXPECT_TRUE(settings.side_by_side);
  settings.rig = Rig(160, 120);
  CameraFrameSource source(settings);
  datasets::StereoFrame frame;
  ASSERT_EQ(source.Next(frame), FrameStatus::kFrame) << source.last_error();
  EXPECT_NEAR(cv::mean(frame.left)[0], 40, 4) << "left half is cam0";
  EXPECT_NEAR(cv::mean(frame.right)[0], 200, 4) << "right half is cam1";
}

TEST(CameraFrameSource, ImageSequencePatternIsACamera) {
  ScratchDir dir;
  for (int k = 0; k < 4; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "l_%03d.png", k);
    cv::imwrite((dir / name).string(), NumberedFrame({64, 48}, k, 30));
    std::snprintf(name, sizeof name, "r_%03d.png", k);
    cv::imwrite((dir / name).string(), NumberedFrame({64, 48}, k, 35));
  }
  CameraSourceSettings settings;
  settings.left = (dir / "l_%03d.png").string();
  settings.right = (dir / "r_%03d.png").string();
  settings.rig = Rig(64, 48, 20);
  CameraFrameSource source(settings);
  datasets::StereoFrame frame;
  for (int k = 0; k < 4; ++k) {
    ASSERT_EQ(source.Next(frame), FrameStatus::kFrame) << source.last_error();
    EXPECT_NEAR(cv::mean(frame.right)[0], 35 + 10 * k, 0.5) << "PNG sequences are lossless";
    EXPECT_EQ(frame.t_ns, k * 50'000'000LL);
  }
  EXPECT_EQ(source.Next(frame), FrameStatus::kEnd);
}

TEST(CameraFrameSource, CameraThatCannotBeOpenedIsNamed) {
  ScratchDir dir;
  CameraSourceSettings settings;
  settings.left = (dir / "missing-left.avi").string();
  settings.right = (dir / "missing-right.avi").string();
  settings.rig = Rig(160, 120);
  try {
    CameraFrameSource source(settings);
    FAIL() << "expected a missing video to be reported";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing-left.avi"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be opened"), std::string::npos) << e.what();
  }
  settings.left = "/dev/video-pointguard-none";
  EXPECT_THROW(CameraFrameSource{settings}, std::runtime_error);
}

TEST(CameraFrameSource, CameraThatStopsMidRunIsCountedAndEndsWithTheReason) {
  ScratchDir dir;
  WriteVideo(dir / "left.avi", {160, 120}, 12, 20);
  WriteVideo(dir / "right.avi", {160, 120}, 4, 25);  // stops after 4 frames
  CameraSourceSettings settings;
  settings.left = (dir / "left.avi").string();
  settings.right = (dir / "right.avi").string();
  settings.rig = Rig(160, 120);
  settings.max_consecutive_failures = 3;
  CameraFrameSource source(settings);
  datasets::StereoFrame frame;
  int frames = 0, drops = 0;
  FrameStatus status;
  for (int reads = 0; (status = source.Next(frame)) != FrameStatus::kEnd; ++reads) {
    ASSERT_LT(reads, 50) << "the source must end, not spin";
    if (status == FrameStatus::kFrame) ++frames;
    if (status == FrameStatus::kDropped) {
      ++drops;
      EXPECT_NE(source.last_error().find("cam1"), std::string::npos) << source.last_error();
    }
  }
  EXPECT_EQ(frames, 4);
  EXPECT_EQ(drops, 2) << "two drops, then the third consecutive failure ends the run";
  EXPECT_EQ(source.dropped(), 2u);
  EXPECT_NE(source.last_error().find("stopped delivering"), std::string::npos) << source.last_error();
  EXPECT_NE(source.last_error().find("right.avi"), std::string::npos) << source.last_error();
}

TEST(CameraFrameSource, FrameOfTheWrongSizeIsDroppedWithTheSizes) {
  ScratchDir dir;
  WriteVideo(dir / "left.avi", {160, 120}, 2, 20);
  WriteVideo(dir / "right.avi", {160, 120}, 2, 20);
  CameraSourceSettings settings;
  settings.left = (dir / "left.avi").string();
  settings.right = (dir / "right.avi").string();
  settings.rig = Rig(320, 240);  // the calibration is for another resolution
  CameraFrameSource source(settings);
  datasets::StereoFrame frame;
  EXPECT_EQ(source.Next(frame), FrameStatus::kDropped);
  EXPECT_NE(source.last_error().find("160x120"), std::string::npos) << source.last_error();
  EXPECT_NE(source.last_error().find("320x240"), std::string::npos) << source.last_error();
}

TEST(CameraFrameSource, SpecsAreParsedOrRejectedByName) {
  CameraSourceSettings s;
  ParseCameraSpec("0,1", s);
  EXPECT_EQ(s.left, "0");
  EXPECT_EQ(s.right, "1");
  EXPECT_FALSE(s.side_by_side);
  ParseCameraSpec("v4l2src device=/dev/video0 ! video/x-raw,width=640 ! appsink || "
                  "v4l2src device=/dev/video1 ! video/x-raw,width=640 ! appsink",
                  s);
  EXPECT_EQ(s.right, "v4l2src device=/dev/video1 ! video/x-raw,width=640 ! appsink");
  ParseCameraSpec("sbs:/dev/video4", s);
  EXPECT_TRUE(s.side_by_side);
  EXPECT_EQ(s.left, "/dev/video4");
  for (const char* bad : {"0", ",1", "0,", "a,b,c", "sbs:"}) {
    EXPECT_THROW(ParseCameraSpec(bad, s), std::invalid_argument) << bad;
  }
}

TEST(SimFrameSource, RendersAtTheRigRateUntilTheSimulationEnds) {
  const calibration::StereoRig rig = Rig(32, 24, 20);
  int calls = 0;
  SimFrameSource source(rig, [&](std::int64_t t_ns, cv::Mat& left, cv::Mat& right) {
    if (++calls > 3) return false;
    left = cv::Mat(24, 32, CV_8UC1, cv::Scalar(static_cast<double>(t_ns / 50'000'000)));
    right = calls == 2 ? cv::Mat(10, 10, CV_8UC1) : left.clone();
    return true;
  }, 1'000'000'000);
  datasets::StereoFrame frame;
  ASSERT_EQ(source.Next(frame), FrameStatus::kFrame);
  EXPECT_EQ(frame.t_ns, 1'000'000'000);
  EXPECT_EQ(source.Next(frame), FrameStatus::kDropped) << "a 10x10 right image is not the rig's";
  EXPECT_NE(source.last_error().find("10x10"), std::string::npos) << source.last_error();
  ASSERT_EQ(source.Next(frame), FrameStatus::kFrame);
  EXPECT_EQ(frame.t_ns, 1'100'000'000);
  EXPECT_EQ(source.Next(frame), FrameStatus::kEnd);
}

}  // namespace
}  // namespace pointguard::perception
