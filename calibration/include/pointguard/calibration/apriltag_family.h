#pragma once
// libapriltag tag families as RAII objects, and tag bitmaps for renderers and boards.
#include <memory>
#include <string>

#include <opencv2/core.hpp>

struct apriltag_family;

namespace pointguard::calibration {

class TagFamily {
 public:
  // Supported: "tag36h11" (the project default), "tag25h9", "tag16h5", "tagStandard41h12".
  // Throws std::invalid_argument naming the family for anything else.
  explicit TagFamily(const std::string& name);
  ~TagFamily();
  TagFamily(const TagFamily&) = delete;
  TagFamily& operator=(const TagFamily&) = delete;

  const std::string& name() const { return name_; }
  int size() const;  // number of codes (ids 0 .. size()-1)
  // Cells across the black outer border (8 for tag36h11): the physical tag_size in the
  // datasets is this border's edge length.
  int width_at_border() const;
  // Cells across the whole code image including its white outer ring (10 for tag36h11).
  int total_width() const;

  // The tag's bitmap, CV_8UC1, total_width() x total_width() cells, one pixel per cell,
  // 0 = black, 255 = white, the black border at cells [b, total-b) with b = (total - border)/2.
  // Throws std::out_of_range naming the id when it is not in the family.
  cv::Mat Bitmap(int id) const;

  apriltag_family* raw() const { return family_; }

 private:
  std::string name_;
  apriltag_family* family_ = nullptr;
  void (*destroy_)(apriltag_family*) = nullptr;
};

}  // namespace pointguard::calibration
