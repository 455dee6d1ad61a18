#pragma once
// PNG encoding of the figures (8-bit BGR, non-interlaced, RGB in the file).
//
// A figure is flat colour with thin anti-aliased lines. Each row takes the None, Sub or Up
// filter with the smallest sum of |byte| (libpng's heuristic over its three cheap filters;
// Average and Paeth gain nothing on such images), and the rows are deflated by libdeflate at
// level 6: about 2x faster than cv::imwrite at zlib level 6, for files of about the same size
// (tests/bench/plot_bench.cpp measures both side by side).
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace pointguard::app {

// The PNG file's bytes. Throws std::invalid_argument unless `bgr` is a non-empty CV_8UC3, and
// std::runtime_error if libdeflate fails (out of memory).
std::vector<std::uint8_t> EncodeBgrPng(const cv::Mat& bgr);

}  // namespace pointguard::app
