#pragma once
// Reading dataset images as 8-bit greyscale, the form perception consumes.
//
// ASL/EuRoC datasets and `pointguard generate` store 8-bit greyscale, non-interlaced PNG.
// Those decode on a direct path: one libdeflate call over the joined IDAT chunks and a
// branch-free unfilter into the caller's buffer. It gives exactly the pixels of
// cv::imread(path, cv::IMREAD_GRAYSCALE) (tests/datasets/grey_image_test.cpp compares them
// on every PNG filter type) at about 60 % of its cost; for a 60 s stereo dataset decoding
// is most of a lockstep run. Every other file (JPEG, colour or 16-bit PNG, interlaced PNG,
// a chunk CRC that does not match) goes to cv::imread unchanged, so the direct path can
// only add speed, never change what a file decodes to.
#include <cstdint>
#include <filesystem>
#include <span>

#include <opencv2/core.hpp>

namespace pointguard::datasets {

// Decodes `path` into `image` (CV_8UC1), reusing image's buffer when it is the only owner
// of one of the right size. Returns false, leaving `image` empty, when the file cannot be
// read or decoded. Thread-safe: scratch buffers are per thread.
bool ReadGreyImage(const std::filesystem::path& path, cv::Mat& image);

// The same on a file's bytes in memory (the fuzz target's entry point).
bool DecodeGreyImage(std::span<const std::uint8_t> bytes, cv::Mat& image);

// True for a PNG with a chunk, before IEND, that claims more bytes than the file holds:
// truncated or corrupt, refused by DecodeGreyImage before OpenCV (libpng would allocate and
// zero the claimed length first).
bool PngClaimsMoreThanItHolds(std::span<const std::uint8_t> bytes);

}  // namespace pointguard::datasets
