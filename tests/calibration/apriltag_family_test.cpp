#include "pointguard/calibration/apriltag_family.h"

#include <gtest/gtest.h>

namespace pointguard::calibration {
namespace {

TEST(TagFamily, Tag36h11BitmapHasBlackBorderInsideWhiteRing) {
  const TagFamily family("tag36h11");
  ASSERT_EQ(family.total_width(), 10);
  ASSERT_EQ(family.width_at_border(), 8);
  const cv::Mat bitmap = family.Bitmap(0);
  ASSERT_EQ(bitmap.rows, 10);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(bitmap.at<uint8_t>(0, i), 255) << "outer ring must be white at column " << i;
    EXPECT_EQ(bitmap.at<uint8_t>(i, 9), 255) << "outer ring must be white at row " << i;
  }
  for (int i = 1; i < 9; ++i) {
    EXPECT_EQ(bitmap.at<uint8_t>(1, i), 0) << "border must be black at column " << i;
    EXPECT_EQ(bitmap.at<uint8_t>(i, 1), 0) << "border must be black at row " << i;
  }
}

TEST(TagFamily, UnknownFamilyAndIdAreRejectedByName) {
  EXPECT_THROW(TagFamily("tag99h1"), std::invalid_argument);
  const TagFamily family("tag36h11");
  EXPECT_EQ(family.size(), 587);
  EXPECT_THROW(family.Bitmap(587), std::out_of_range);
}

}  // namespace
}  // namespace pointguard::calibration
