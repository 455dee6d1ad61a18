#include "pointguard/calibration/apriltag_detector.h"

#include <apriltag/apriltag.h>
#include <gtest/gtest.h>

#include <limits>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "pointguard/calibration/apriltag_family.h"

namespace pointguard::calibration {
namespace {

const char* const kUpstreamImage =
    POINTGUARD_SOURCE_DIR "/tests/perception/data/apriltag-upstream/34139872896_defdb2f8d9_c.jpg";

// A white image with tag36h11 `id` drawn with its outer black edge `edge_px` wide at (x, y).
cv::Mat ImageWithTag(int id, int edge_px, int x, int y, cv::Size size = {320, 240}) {
  const TagFamily family("tag36h11");
  const cv::Mat bitmap = family.Bitmap(id);
  const int cell = edge_px / family.width_at_border();
  cv::Mat tag;
  cv::resize(bitmap, tag, {}, cell, cell, cv::INTER_NEAREST);
  cv::Mat image(size, CV_8UC1, cv::Scalar(255));
  tag.copyTo(image(cv::Rect(x - cell, y - cell, tag.cols, tag.rows)));
  return image;
}

TEST(AprilTagDetector, DefaultSettingsAreTheLibraryDefaults) {
  apriltag_detector_t* reference = apriltag_detector_create();
  const AprilTagDetectorSettings defaults;
  EXPECT_EQ(defaults.family, "tag36h11");
  EXPECT_EQ(defaults.quad_decimate, reference->quad_decimate);
  EXPECT_EQ(defaults.quad_sigma, reference->quad_sigma);
  EXPECT_EQ(defaults.refine_edges, reference->refine_edges);
  EXPECT_EQ(defaults.decode_sharpening, reference->decode_sharpening);
  EXPECT_EQ(defaults.nthreads, reference->nthreads);
  EXPECT_EQ(defaults.max_hamming, 2) << "apriltag_detector_add_family corrects 2 bits";
  apriltag_detector_destroy(reference);
}

TEST(AprilTagDetector, InvalidSettingsAreRejectedByName) {
  AprilTagDetectorSettings settings;
  settings.quad_decimate = 0.5f;
  try {
    AprilTagDetector detector(settings);
    FAIL() << "expected quad_decimate 0.5 to be rejected";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("quad_decimate"), std::string::npos) << e.what();
  }
  settings = {};
  settings.nthreads = 0;
  EXPECT_THROW(AprilTagDetector{settings}, std::invalid_argument);
  settings = {};
  settings.family = "tag99h1";
  EXPECT_THROW(AprilTagDetector{settings}, std::invalid_argument);
}

// Building a detector with `settings` throws, naming what `message` says.
void ExpectRejected(const AprilTagDetectorSettings& settings, const std::string& message) {
  try {
    AprilTagDetector detector(settings);
    ADD_FAILURE() << "expected to be rejected: " << message;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
  }
}

// libapriltag reads outside its buffers (a segfault at 250 on 640x480) when decimation leaves
// under one 4 px threshold tile: the settings name the field and the value instead.
TEST(AprilTagDetector, DecimationBeyondWhatLibapriltagSurvivesIsRejected) {
  for (const float decimate : {250.0f, 1000.0f, 1e9f, 33.0f, std::numeric_limits<float>::infinity()}) {
    AprilTagDetectorSettings settings;
    settings.quad_decimate = decimate;
    ExpectRejected(settings, "quad_decimate: " + std::to_string(decimate) + " must be in 1..32");
  }
  AprilTagDetector detector;
  const cv::Mat image = ImageWithTag(5, 64, 100, 80);
  EXPECT_THROW(detector.Detect(image, cv::Rect(0, 0, image.cols, image.rows), 250.0f),
               std::invalid_argument);
}

// At the bound, every image and window either fits libapriltag's threshold tiles or gives no
// detections without calling it.
TEST(AprilTagDetector, ImagesDecimatedUnderOneThresholdTileGiveNoDetections) {
  const cv::Mat image = ImageWithTag(5, 160, 40, 40, {640, 480});
  AprilTagDetectorSettings coarsest;
  coarsest.quad_decimate = kMaxQuadDecimate;
  AprilTagDetector detector(coarsest);
  detector.Detect(image);  // 20x15 px after decimation: searched
  for (const int side : {8, 9, 15, 16, 17, 40, 127, 128}) {
    for (const float decimate : {1.0f, 1.5f, 2.0f, 4.0f, kMaxQuadDecimate}) {
      SCOPED_TRACE(std::to_string(side) + " px window at quad_decimate " + std::to_string(decimate));
      detector.Detect(image, cv::Rect(30, 30, side, side), decimate);  // must stay in libapriltag's buffers
    }
  }
  AprilTagDetectorSettings by4;
  by4.quad_decimate = 4.0f;
  EXPECT_TRUE(AprilTagDetector(by4).Detect(image, cv::Rect(0, 0, 15, 240)).empty())
      << "15 px decimate to 3, under one threshold tile";
}

// libapriltag's quad_sigma Gaussian writes outside its rows when the kernel (4 sigma) is over
// twice the decimated image (heap corruption at 200 on 640x480), and sizes it on the stack.
TEST(AprilTagDetector, BlurBeyondWhatLibapriltagSurvivesIsRejected) {
  for (const float sigma : {200.0f, 1000.0f, 1e6f, 20.5f, -1.0f, std::numeric_limits<float>::quiet_NaN()}) {
    AprilTagDetectorSettings settings;
    settings.quad_sigma = sigma;
    ExpectRejected(settings, "quad_sigma: " + std::to_string(sigma) + " must be in 0..20");
  }
}

// A blur kernel over twice the (decimated) image gives no detections without calling
// libapriltag; one that fits is applied as before.
TEST(AprilTagDetector, ImagesUnderHalfTheBlurKernelGiveNoDetections) {
  const cv::Mat image = ImageWithTag(5, 160, 40, 40, {640, 480});
  AprilTagDetectorSettings extreme;
  extreme.quad_decimate = kMaxQuadDecimate;
  extreme.quad_sigma = kMaxQuadSigma;
  AprilTagDetector detector(extreme);
  EXPECT_TRUE(detector.Detect(image).empty()) << "20x15 px after decimation, under half the 81 px kernel";
  for (const int side : {8, 40, 41, 42, 81, 82, 83, 160}) {
    for (const float decimate : {1.0f, 1.5f, 2.0f, 4.0f}) {
      SCOPED_TRACE(std::to_string(side) + " px window at quad_decimate " + std::to_string(decimate));
      detector.Detect(image, cv::Rect(30, 30, side, side), decimate);  // must stay in libapriltag's buffers
    }
  }
  AprilTagDetectorSettings blurred;
  blurred.quad_decimate = 1.0f;
  blurred.quad_sigma = 2.0f;  // a 9 px kernel: needs 5 px
  const cv::Mat small = ImageWithTag(5, 48, 20, 20, {100, 100});
  AprilTagDetector blurred_detector(blurred);
  EXPECT_EQ(blurred_detector.Detect(small).size(), 1u) << "the kernel fits: the tag is found";
  blurred.quad_sigma = 10.0f;  // a 41 px kernel: needs 21 px
  AprilTagDetector wide_detector(blurred);
  EXPECT_TRUE(wide_detector.Detect(small, cv::Rect(0, 0, 100, 20)).empty()) << "20 px rows";
  wide_detector.Detect(small, cv::Rect(0, 0, 100, 21));  // 21 px rows: searched, in bounds
}

TEST(AprilTagDetector, SyntheticTagIsFoundWithItsIdAndCornersInLibraryOrder) {
  const int edge = 80, x = 100, y = 60;
  const cv::Mat image = ImageWithTag(42, edge, x, y);
  AprilTagDetector detector;
  const std::vector<TagDetection> detections = detector.Detect(image);
  ASSERT_EQ(detections.size(), 1u) << "expected exactly the one drawn tag";
  const TagDetection& det = detections[0];
  EXPECT_EQ(det.id, 42);
  EXPECT_EQ(det.family, "tag36h11");
  EXPECT_EQ(det.hamming, 0);
  EXPECT_GT(det.decision_margin, 50.0);
  // The black square spans pixels [x, x + edge) and [y, y + edge). libapriltag winds
  // (-1,1), (1,1), (1,-1), (-1,-1) of the tag, which is bottom-left, bottom-right, top-right,
  // top-left in the image (y down); the exact sub-pixel convention is checked on real data.
  const Eigen::Vector2d expected[4] = {{x, y + edge}, {x + edge, y + edge}, {x + edge, y}, {x, y}};
  for (int k = 0; k < 4; ++k) {
    EXPECT_LT((det.corners_px[k] - expected[k]).norm(), 1.0)
        << "corner " << k << " at " << det.corners_px[k].transpose() << ", expected near "
        << expected[k].transpose();
  }
  EXPECT_LT((det.center_px - Eigen::Vector2d(x + edge / 2.0, y + edge / 2.0)).norm(), 1.0);
}

TEST(AprilTagDetector, WindowDetectionReportsFullImageCoordinates) {
  const cv::Mat image = cv::imread(kUpstreamImage, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty()) << kUpstreamImage;
  AprilTagDetector detector;
  const std::vector<TagDetection> full = detector.Detect(image);
  ASSERT_FALSE(full.empty());
  for (const TagDetection& tag : full) {
    // A window aligned to the threshold tiles (8 px at decimation 2) sees the same quad.
    const int x0 = (static_cast<int>(tag.center_px.x()) - 40) & ~7;
    const int y0 = (static_cast<int>(tag.center_px.y()) - 40) & ~7;
    const std::vector<TagDetection> in_window = detector.Detect(image, cv::Rect(x0, y0, 80, 80));
    const TagDetection* match = nullptr;
    for (const TagDetection& w : in_window) {
      if ((w.center_px - tag.center_px).norm() < 2.0) match = &w;
    }
    ASSERT_NE(match, nullptr) << "tag at " << tag.center_px.transpose() << " not found in window";
    for (int k = 0; k < 4; ++k) {
      EXPECT_LT((match->corners_px[k] - tag.corners_px[k]).norm(), 0.05)
          << "corner " << k << " of the tag at " << tag.center_px.transpose();
    }
  }
}

TEST(AprilTagDetector, WindowIsClippedToTheImage) {
  const cv::Mat image = ImageWithTag(3, 64, 200, 120);
  AprilTagDetector detector;
  const auto detections = detector.Detect(image, cv::Rect(150, 80, 1000, 1000));
  ASSERT_EQ(detections.size(), 1u);
  EXPECT_EQ(detections[0].id, 3);
  EXPECT_TRUE(detector.Detect(image, cv::Rect(-50, -50, 20, 20)).empty())
      << "a window outside the image holds no tag";
}

TEST(AprilTagDetector, EmptyOrNonGreyImageGivesNoDetections) {
  AprilTagDetector detector;
  EXPECT_TRUE(detector.Detect(cv::Mat()).empty());
  cv::Mat colour;
  cv::cvtColor(ImageWithTag(1, 64, 100, 100), colour, cv::COLOR_GRAY2BGR);
  EXPECT_TRUE(detector.Detect(colour).empty()) << "colour input is the caller's to convert";
}

// One detector serves every decimation: a call's own quad_decimate gives exactly what a
// detector built with that setting finds, and the next default call is unaffected by it.
TEST(AprilTagDetector, PerCallDecimationEqualsADetectorBuiltWithIt) {
  const cv::Mat image = cv::imread(kUpstreamImage, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(image.empty()) << kUpstreamImage;
  const cv::Rect whole(0, 0, image.cols, image.rows);
  AprilTagDetector shared;
  const std::vector<TagDetection> default_first = shared.Detect(image);
  for (const float decimate : {1.0f, 3.0f, 4.0f, 1.5f}) {
    AprilTagDetectorSettings settings;
    settings.quad_decimate = decimate;
    AprilTagDetector own(settings);
    const std::vector<TagDetection> expected = own.Detect(image);
    const std::vector<TagDetection> got = shared.Detect(image, whole, decimate);
    SCOPED_TRACE("quad_decimate " + std::to_string(decimate));
    ASSERT_FALSE(expected.empty());
    ASSERT_EQ(got.size(), expected.size());
    for (std::size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].id, expected[i].id);
      EXPECT_EQ(got[i].hamming, expected[i].hamming);
      EXPECT_EQ(got[i].decision_margin, expected[i].decision_margin);
      for (int k = 0; k < 4; ++k) EXPECT_EQ(got[i].corners_px[k], expected[i].corners_px[k]);
    }
  }
  const std::vector<TagDetection> default_again = shared.Detect(image);
  ASSERT_EQ(default_again.size(), default_first.size());
  for (std::size_t i = 0; i < default_again.size(); ++i) {
    EXPECT_EQ(default_again[i].corners_px[0], default_first[i].corners_px[0]) << "the settings' decimation again";
  }
  EXPECT_THROW(shared.Detect(image, whole, 0.5f), std::invalid_argument);
  EXPECT_THROW(shared.Detect(image, whole, std::numeric_limits<float>::quiet_NaN()), std::invalid_argument);
}

TEST(AprilTagDetector, MovedDetectorKeepsWorking) {
  AprilTagDetector first;
  AprilTagDetector second(std::move(first));
  EXPECT_EQ(second.Detect(ImageWithTag(7, 64, 100, 80)).size(), 1u);
}

}  // namespace
}  // namespace pointguard::calibration
