#include "pointguard/app/plot/png_encoder.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/app/plot/figure.h"

namespace pointguard::app {
namespace {

cv::Mat Decoded(const std::vector<std::uint8_t>& png) {
  return cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<std::uint8_t*>(png.data())),
                      cv::IMREAD_UNCHANGED);
}

bool SamePixels(const cv::Mat& a, const cv::Mat& b) {
  if (a.size() != b.size() || a.type() != b.type()) return false;
  const cv::Mat differs = a != b;
  return cv::countNonZero(differs.reshape(1)) == 0;
}

// A figure like the run plots: flat colour, text, anti-aliased lines.
cv::Mat FigureImage() {
  std::vector<double> t, y;
  for (int i = 0; i < 2000; ++i) {
    t.push_back(0.005 * i);
    y.push_back(std::sin(0.01 * i) + 0.05 * std::sin(0.7 * i));
  }
  Figure figure{.title = "png encoder", .x_label = "t [s]"};
  Panel panel{.y_label = "y"};
  panel.series.push_back({.label = "y", .x = t, .y = y, .color = kBlue});
  figure.panels.push_back(panel);
  return RenderFigure(figure);
}

// libpng (through cv::imdecode) reads back exactly the pixels written, whatever filter each
// row took: flat rows (None), horizontal gradients (Sub), vertical repeats (Up), noise.
TEST(PngEncoder, DecodesToTheSamePixels) {
  std::mt19937 random(7);
  std::vector<cv::Mat> images;
  cv::Mat noise(37, 53, CV_8UC3);
  cv::randu(noise, cv::Scalar::all(0), cv::Scalar::all(256));
  images.push_back(noise);
  cv::Mat gradient(20, 300, CV_8UC3);
  for (int r = 0; r < gradient.rows; ++r) {
    for (int c = 0; c < gradient.cols; ++c) gradient.at<cv::Vec3b>(r, c) = cv::Vec3b(c & 0xff, (2 * c) & 0xff, r);
  }
  images.push_back(gradient);
  images.emplace_back(1, 1, CV_8UC3, cv::Scalar(1, 2, 3));
  images.emplace_back(5, 1, CV_8UC3, cv::Scalar(250, 0, 7));
  images.push_back(FigureImage());
  images.push_back(FigureImage()(cv::Rect(3, 5, 401, 203)));  // a view with a row step > width
  for (const cv::Mat& image : images) {
    SCOPED_TRACE(std::to_string(image.cols) + "x" + std::to_string(image.rows));
    const cv::Mat back = Decoded(EncodeBgrPng(image));
    ASSERT_FALSE(back.empty()) << "not a PNG libpng can read";
    EXPECT_TRUE(SamePixels(back, image));
  }
}

// On a figure the three cheap filters and libdeflate stay within 10 % of libpng's five
// filters at zlib level 6 (what WritePng used before).
TEST(PngEncoder, FiguresCompressAboutAsWellAsLibpngAtLevel6) {
  const cv::Mat image = FigureImage();
  std::vector<std::uint8_t> reference;
  ASSERT_TRUE(cv::imencode(".png", image, reference, {cv::IMWRITE_PNG_COMPRESSION, 6}));
  const std::vector<std::uint8_t> png = EncodeBgrPng(image);
  EXPECT_LT(static_cast<double>(png.size()), 1.10 * static_cast<double>(reference.size()))
      << png.size() << " bytes vs libpng's " << reference.size();
}

TEST(PngEncoder, RejectsImagesThatAreNotBgr) {
  EXPECT_THROW(EncodeBgrPng(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(EncodeBgrPng(cv::Mat(4, 4, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
  EXPECT_THROW(EncodeBgrPng(cv::Mat(4, 4, CV_16UC3, cv::Scalar(0))), std::invalid_argument);
}

}  // namespace
}  // namespace pointguard::app
