#include "pointguard/calibration/apriltag_detector.h"

#include <apriltag/apriltag.h>
#include <apriltag/common/zarray.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "pointguard/calibration/apriltag_family.h"

namespace pointguard::calibration {
namespace {

constexpr int kThresholdTilePx = 4;  // libapriltag thresholds the decimated image in 4x4 tiles

std::string DecimateRule() {
  return "must be in 1.." + std::to_string(static_cast<int>(kMaxQuadDecimate));
}

bool ValidDecimate(float quad_decimate) {
  return std::isfinite(quad_decimate) && quad_decimate >= 1.0f && quad_decimate <= kMaxQuadDecimate;
}

// libapriltag's image_u8_decimate: 1.5 keeps two pixels of three, any other factor every
// (int)factor-th pixel.
int DecimatedLength(int length, float quad_decimate) {
  if (quad_decimate <= 1.0f) return length;
  if (quad_decimate == 1.5f) return length / 3 * 2;
  return 1 + (length - 1) / static_cast<int>(quad_decimate);
}

// The shortest side libapriltag's stages stay inside: one threshold tile, and half its blur
// kernel (its convolution writes before the row's start when the kernel is over twice as long).
int MinDecimatedSide(float quad_sigma) {
  int kernel = static_cast<int>(4 * quad_sigma);  // as apriltag_detector_detect sizes it
  if (kernel % 2 == 0) ++kernel;
  return std::max(kThresholdTilePx, kernel > 1 ? kernel / 2 + 1 : 0);
}

}  // namespace

void ValidateAprilTagDetectorSettings(const AprilTagDetectorSettings& settings) {
  auto fail = [](const std::string& field, const std::string& value, const std::string& rule) {
    throw std::invalid_argument("apriltag detector: " + field + ": " + value + " " + rule);
  };
  if (!ValidDecimate(settings.quad_decimate)) {
    fail("quad_decimate", std::to_string(settings.quad_decimate), DecimateRule());
  }
  if (!(std::isfinite(settings.quad_sigma) && settings.quad_sigma >= 0.0f &&
        settings.quad_sigma <= kMaxQuadSigma)) {
    fail("quad_sigma", std::to_string(settings.quad_sigma),
         "must be in 0.." + std::to_string(static_cast<int>(kMaxQuadSigma)));
  }
  if (!(std::isfinite(settings.decode_sharpening) && settings.decode_sharpening >= 0.0)) {
    fail("decode_sharpening", std::to_string(settings.decode_sharpening), "must be >= 0");
  }
  if (settings.nthreads < 1 || settings.nthreads > 64) {
    fail("nthreads", std::to_string(settings.nthreads), "must be in 1..64");
  }
  if (settings.max_hamming < 0 || settings.max_hamming > kMaxHamming) {
    fail("max_hamming", std::to_string(settings.max_hamming), "must be in 0.." + std::to_string(kMaxHamming));
  }
}

AprilTagDetector::AprilTagDetector(const AprilTagDetectorSettings& settings)
    : settings_(settings) {
  ValidateAprilTagDetectorSettings(settings_);
  // libapriltag keeps per-detector decode tables inside the family: one family per detector.
  family_ = std::make_unique<TagFamily>(settings_.family);
  detector_ = apriltag_detector_create();
  if (detector_ == nullptr) throw std::runtime_error("apriltag_detector_create failed");
  detector_->quad_decimate = settings_.quad_decimate;
  detector_->quad_sigma = settings_.quad_sigma;
  detector_->refine_edges = settings_.refine_edges;
  detector_->decode_sharpening = settings_.decode_sharpening;
  detector_->nthreads = settings_.nthreads;
  apriltag_detector_add_family_bits(detector_, family_->raw(), settings_.max_hamming);
}

AprilTagDetector::~AprilTagDetector() {
  if (detector_ != nullptr) apriltag_detector_destroy(detector_);
}

AprilTagDetector::AprilTagDetector(AprilTagDetector&& other) noexcept
    : settings_(std::move(other.settings_)),
      family_(std::move(other.family_)),
      detector_(std::exchange(other.detector_, nullptr)) {}

AprilTagDetector& AprilTagDetector::operator=(AprilTagDetector&& other) noexcept {
  if (this != &other) {
    if (detector_ != nullptr) apriltag_detector_destroy(detector_);
    settings_ = std::move(other.settings_);
    family_ = std::move(other.family_);
    detector_ = std::exchange(other.detector_, nullptr);
  }
  return *this;
}

std::vector<TagDetection> AprilTagDetector::Detect(const cv::Mat& grey) {
  return Detect(grey, cv::Rect(0, 0, grey.cols, grey.rows));
}

std::vector<TagDetection> AprilTagDetector::Detect(const cv::Mat& grey, const cv::Rect& window) {
  return Detect(grey, window, settings_.quad_decimate);
}

std::vector<TagDetection> AprilTagDetector::Detect(const cv::Mat& grey, const cv::Rect& window,
                                                   float quad_decimate) {
  std::vector<TagDetection> detections;
  if (!ValidDecimate(quad_decimate)) {
    throw std::invalid_argument("apriltag detector: quad_decimate: " + std::to_string(quad_decimate) +
                                " " + DecimateRule());
  }
  if (detector_ == nullptr || grey.empty() || grey.type() != CV_8UC1) return detections;
  const cv::Rect clipped = window & cv::Rect(0, 0, grey.cols, grey.rows);
  // libapriltag needs a few pixels to fit a quad at all; tinier windows cannot hold a tag.
  if (clipped.width < 8 || clipped.height < 8) return detections;
  // Nor can one that libapriltag's stages would overrun (a threshold tile, the blur kernel).
  const int min_side = MinDecimatedSide(settings_.quad_sigma);
  if (DecimatedLength(clipped.width, quad_decimate) < min_side ||
      DecimatedLength(clipped.height, quad_decimate) < min_side) {
    return detections;
  }
  const cv::Mat view = grey(clipped);
  detector_->quad_decimate = quad_decimate;  // read afresh by every apriltag_detector_detect
  // libapriltag reads the pixels in place (it never writes to the input image).
  image_u8_t image{.width = view.cols,
                   .height = view.rows,
                   .stride = static_cast<int32_t>(view.step[0]),
                   .buf = view.data};
  zarray_t* found = apriltag_detector_detect(detector_, &image);
  if (found == nullptr) return detections;
  const int count = zarray_size(found);
  detections.reserve(static_cast<std::size_t>(count));
  const Eigen::Vector2d offset(clipped.x, clipped.y);
  for (int i = 0; i < count; ++i) {
    apriltag_detection_t* raw = nullptr;
    zarray_get(found, i, &raw);
    TagDetection& det = detections.emplace_back();
    det.family = settings_.family;
    det.id = raw->id;
    det.hamming = raw->hamming;
    det.decision_margin = raw->decision_margin;
    det.center_px = Eigen::Vector2d(raw->c[0], raw->c[1]) + offset;
    for (int k = 0; k < 4; ++k) {
      det.corners_px[static_cast<std::size_t>(k)] =
          Eigen::Vector2d(raw->p[k][0], raw->p[k][1]) + offset;
    }
  }
  apriltag_detections_destroy(found);
  return detections;
}

}  // namespace pointguard::calibration
