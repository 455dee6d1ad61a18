// perception_range_report DATASET: detection rate and error per distance band, TargetPerception
// (as `track` runs it) next to plain libapriltag at quad_decimate 1 and 2 on the same images,
// as a Markdown table (docs/perception.md).
#include <cstring>
#include <exception>
#include <iostream>

#include "pointguard/perception/range_report.h"

int main(int argc, char** argv) {
  if (argc != 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::cout << "usage: perception_range_report DATASET\n"
                 "  DATASET: an ASL/EuRoC dataset with targets0 ground truth (pointguard generate)\n"
                 "  prints, per 0.25 m band of true depth and per target: the share of frames\n"
                 "  libapriltag (its defaults, quad_decimate 2 and 1, whole images) decoded in both\n"
                 "  eyes, the share pointguard's perception triangulated, and each one's rms error\n"
                 "  relative to depth\n";
    return argc == 2 ? 0 : 1;
  }
  try {
    pointguard::perception::PrintRangeReport(pointguard::perception::MeasureRange(argv[1]), std::cout);
  } catch (const std::exception& e) {
    std::cerr << "perception_range_report: error: " << e.what() << '\n';
    return 1;
  }
  return 0;
}
