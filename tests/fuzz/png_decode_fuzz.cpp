// PNG decoding as the dataset reader does it (datasets/src/grey_image.cpp: its own path for
// 8-bit grey PNGs, OpenCV for the rest), checked against OpenCV: both fail, or both give the
// same pixels.
#include <cstdlib>
#include <cstring>

#include <opencv2/imgcodecs.hpp>

#include "fuzz_support.h"
#include "pointguard/datasets/grey_image.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // OpenCV allocates the header's claimed size before it reads the data (up to 2^30 pixels by
  // default); the limit keeps those allocations under libFuzzer's.
  setenv("OPENCV_IO_MAX_IMAGE_PIXELS", "4194304", 1);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  // Only PNG: OpenCV's other decoders (JPEG, TIFF, ...) are not pointguard's code.
  if (size < 8 || std::memcmp(data, kSignature, 8) != 0) return -1;
  cv::Mat ours;
  const bool ok = pointguard::datasets::DecodeGreyImage({data, size}, ours);
  // Refused before OpenCV, which would allocate the claimed size (regressions/png_decode).
  if (!ok && pointguard::datasets::PngClaimsMoreThanItHolds({data, size})) return 0;
  cv::Mat reference;
  try {
    reference = cv::imdecode(cv::Mat(1, static_cast<int>(size), CV_8UC1, const_cast<std::uint8_t*>(data)),
                             cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
  }
  if (ok != !reference.empty()) std::abort();  // one decoded what the other refused
  if (ok && (ours.size() != reference.size() || cv::norm(ours, reference, cv::NORM_INF) != 0)) std::abort();
  return 0;
}
