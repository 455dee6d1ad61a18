#include "pointguard/calibration/apriltag_family.h"

#include <apriltag/apriltag.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>

#include <stdexcept>

namespace pointguard::calibration {

TagFamily::TagFamily(const std::string& name) : name_(name) {
  if (name == "tag36h11") {
    family_ = tag36h11_create();
    destroy_ = tag36h11_destroy;
  } else if (name == "tag25h9") {
    family_ = tag25h9_create();
    destroy_ = tag25h9_destroy;
  } else if (name == "tag16h5") {
    family_ = tag16h5_create();
    destroy_ = tag16h5_destroy;
  } else if (name == "tagStandard41h12") {
    family_ = tagStandard41h12_create();
    destroy_ = tagStandard41h12_destroy;
  } else {
    throw std::invalid_argument("tag_family: '" + name +
                                "' is not supported (tag36h11, tag25h9, tag16h5, tagStandard41h12)");
  }
}

TagFamily::~TagFamily() {
  if (family_ != nullptr) destroy_(family_);
}

int TagFamily::size() const { return static_cast<int>(family_->ncodes); }
int TagFamily::width_at_border() const { return family_->width_at_border; }
int TagFamily::total_width() const { return family_->total_width; }

cv::Mat TagFamily::Bitmap(int id) const {
  if (id < 0 || id >= size()) {
    throw std::out_of_range("tag id " + std::to_string(id) + " is not in " + name_ + " (0.." +
                            std::to_string(size() - 1) + ")");
  }
  image_u8_t* image = apriltag_to_image(family_, static_cast<uint32_t>(id));
  cv::Mat bitmap(image->height, image->width, CV_8UC1);
  for (int row = 0; row < image->height; ++row) {
    for (int col = 0; col < image->width; ++col) {
      bitmap.at<uint8_t>(row, col) = image->buf[row * image->stride + col];
    }
  }
  image_u8_destroy(image);
  return bitmap;
}

}  // namespace pointguard::calibration
