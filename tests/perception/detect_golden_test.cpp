// Golden detections on real photographs: libapriltag's own reference files (upstream's
// test/data) and ViSP's AprilTag images. See tests/perception/data/README.md.
#include <gtest/gtest.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/calibration/apriltag_detector.h"
#include "pointguard/perception/detect_images.h"
#include "support/scratch_dir.h"

namespace pointguard::perception {
namespace {

using calibration::TagDetection;

const std::filesystem::path kUpstreamDir =
    std::filesystem::path(POINTGUARD_SOURCE_DIR) / "tests/perception/data/apriltag-upstream";
const std::filesystem::path kVispDir = "/usr/share/visp-images-data/ViSP-images/AprilTag";

struct ReferenceTag {
  int id;
  std::array<Eigen::Vector2d, 4> corners_px;
};

// "ID, (x0 y0), (x1 y1), (x2 y2), (x3 y3)" per line.
std::vector<ReferenceTag> ReadUpstreamReference(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot be opened");
  const std::regex line_re(
      R"(^\s*(\d+),\s*\(([-\d.]+) ([-\d.]+)\),\s*\(([-\d.]+) ([-\d.]+)\),\s*\(([-\d.]+) ([-\d.]+)\),\s*\(([-\d.]+) ([-\d.]+)\)\s*$)");
  std::vector<ReferenceTag> tags;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::smatch m;
    if (!std::regex_match(line, m, line_re)) {
      throw std::runtime_error(path.string() + ": malformed line '" + line + "'");
    }
    ReferenceTag tag{std::stoi(m[1]), {}};
    for (int k = 0; k < 4; ++k) {
      tag.corners_px[k] = {std::stod(m[2 + 2 * k]), std::stod(m[3 + 2 * k])};
    }
    tags.push_back(tag);
  }
  return tags;
}

double MaxCornerError(const std::array<Eigen::Vector2d, 4>& a,
                      const std::array<Eigen::Vector2d, 4>& b) {
  double worst = 0;
  for (int k = 0; k < 4; ++k) worst = std::max(worst, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return worst;
}

// Every reference tag is matched by a distinct detection of the same id with each corner
// coordinate within `tolerance_px`, in the same order, and nothing else is detected.
void ExpectSameTagSet(const std::vector<TagDetection>& detections,
                      const std::vector<ReferenceTag>& reference, double tolerance_px) {
  EXPECT_EQ(detections.size(), reference.size()) << "expected exactly the reference set";
  std::vector<bool> used(detections.size(), false);
  for (const ReferenceTag& ref : reference) {
    int best = -1;
    double best_error = tolerance_px;
    for (std::size_t i = 0; i < detections.size(); ++i) {
      if (used[i] || detections[i].id != ref.id) continue;
      const double error = MaxCornerError(detections[i].corners_px, ref.corners_px);
      if (error <= best_error) {
        best_error = error;
        best = static_cast<int>(i);
      }
    }
    ASSERT_GE(best, 0) << "no detection of id " << ref.id << " within " << tolerance_px
                       << " px of the reference corners starting at "
                       << ref.corners_px[0].transpose();
    used[static_cast<std::size_t>(best)] = true;
  }
}

void ExpectUpstreamReference(const std::string& name) {
  const cv::Mat grey = cv::imread((kUpstreamDir / (name + ".jpg")).string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(grey.empty()) << "missing golden image " << name << ".jpg";
  calibration::AprilTagDetector detector;  // the library's defaults, as the references
  ExpectSameTagSet(detector.Detect(grey), ReadUpstreamReference(kUpstreamDir / (name + ".txt")),
                   0.1);
}

TEST(DetectGolden, Upstream33369213973) { ExpectUpstreamReference("33369213973_9d9bb4cc96_c"); }
TEST(DetectGolden, Upstream34085369442) { ExpectUpstreamReference("34085369442_304b6bafd9_c"); }
TEST(DetectGolden, Upstream34139872896) { ExpectUpstreamReference("34139872896_defdb2f8d9_c"); }

// ViSP's files: a line "36h11_id:_<id>" (or a bare id) and then four lines of corners.
std::vector<ReferenceTag> ReadVispCorners(const std::filesystem::path& path, bool row_column) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot be opened");
  std::vector<ReferenceTag> tags;
  std::string line;
  while (std::getline(in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const std::size_t colon = line.find(":_");
    ReferenceTag tag{std::stoi(colon == std::string::npos ? line : line.substr(colon + 2)), {}};
    for (int k = 0; k < 4; ++k) {
      double a = 0, b = 0;
      if (!std::getline(in, line) || !(std::istringstream(line) >> a >> b)) {
        throw std::runtime_error(path.string() + ": tag " + std::to_string(tag.id) +
                                 ": expected four corner lines");
      }
      tag.corners_px[k] = row_column ? Eigen::Vector2d(b, a) : Eigen::Vector2d(a, b);
    }
    tags.push_back(tag);
  }
  return tags;
}

TEST(DetectGolden, VispAprilTagPgmCornersWithinHalfPixel) {
  const cv::Mat grey = cv::imread((kVispDir / "AprilTag.pgm").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(grey.empty()) << "visp-images-data is a set-up dependency: " << kVispDir;
  calibration::AprilTagDetector detector;
  ExpectSameTagSet(detector.Detect(grey),
                   ReadVispCorners(kVispDir / "ground_truth_detection.txt", /*row_column=*/true),
                   0.5);
}

TEST(DetectGolden, VispBenchmark640x480Tag36h11CornersWithinHalfPixel) {
  const std::filesystem::path dir = kVispDir / "benchmark/640x480";
  const cv::Mat grey = cv::imread((dir / "tag36_11_640x480.png").string(), cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(grey.empty()) << "visp-images-data is a set-up dependency: " << dir;
  calibration::AprilTagDetector detector;
  ExpectSameTagSet(detector.Detect(grey),
                   ReadVispCorners(dir / "corners_tag36_11.txt", /*row_column=*/false), 0.5);
}

TEST(DetectImages, PrintsOneJsonLinePerImageAndNamesUnreadableOnes) {
  std::ostringstream out, err;
  const std::filesystem::path good = kUpstreamDir / "34139872896_defdb2f8d9_c.jpg";
  const std::filesystem::path bad = kUpstreamDir / "no-such-image.png";
  const int code = DetectImages({good, bad}, {}, out, err);
  EXPECT_EQ(code, 1) << "an unreadable image makes the exit code 1";
  EXPECT_NE(err.str().find("no-such-image.png"), std::string::npos) << err.str();
  std::istringstream lines(out.str());
  std::string line;
  ASSERT_TRUE(std::getline(lines, line));
  const nlohmann::json json = nlohmann::json::parse(line);
  EXPECT_EQ(json.at("image"), good.string());
  EXPECT_EQ(json.at("width"), 799);
  EXPECT_EQ(json.at("height"), 533);
  ASSERT_EQ(json.at("detections").size(), 7u);
  const nlohmann::json& first = json.at("detections")[0];
  for (const char* key : {"family", "id", "hamming", "decision_margin", "center", "corners"}) {
    EXPECT_TRUE(first.contains(key)) << "detection lacks '" << key << "': " << first.dump();
  }
  EXPECT_EQ(first.at("corners").size(), 4u);
  EXPECT_EQ(first.at("corners")[0].size(), 2u);
  EXPECT_FALSE(std::getline(lines, line)) << "the unreadable image prints no line";
}

// A PNG whose header claims 60000x60000 stopped the batch with OpenCV's text and no file name.
TEST(DetectImages, AnImageOpenCvThrowsForIsNamedAndTheBatchGoesOn) {
  const pointguard::testing::ScratchDir scratch;
  const std::filesystem::path huge = scratch / "huge.png";
  {
    // IHDR 60000x60000 8-bit grey with its CRC, then IEND: OpenCV refuses it with an exception.
    const unsigned char png[] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n', 0, 0, 0, 13, 'I', 'H', 'D', 'R',
                                 0, 0, 0xea, 0x60, 0, 0, 0xea, 0x60, 8, 0, 0, 0, 0, 0, 0, 0, 0,
                                 0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xae, 0x42, 0x60, 0x82};
    std::vector<unsigned char> bytes(std::begin(png), std::end(png));
    std::uint32_t crc = 0xffffffffu;  // the PNG chunk CRC (ISO/IEC 15948 annex D), bit by bit
    for (std::size_t i = 12; i < 29; ++i) {
      crc ^= bytes[i];
      for (int bit = 0; bit < 8; ++bit) crc = (crc >> 1) ^ (0xedb88320u & (0u - (crc & 1u)));
    }
    crc ^= 0xffffffffu;
    for (int k = 0; k < 4; ++k) bytes[29 + k] = static_cast<unsigned char>(crc >> (24 - 8 * k));
    std::ofstream(huge, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                                static_cast<std::streamsize>(bytes.size()));
  }
  const std::filesystem::path good = kUpstreamDir / "34139872896_defdb2f8d9_c.jpg";
  std::ostringstream out, err;
  const int code = DetectImages({huge, good}, {}, out, err);
  EXPECT_EQ(code, 1);
  EXPECT_NE(err.str().find(huge.string() + ": cannot be read as an image"), std::string::npos) << err.str();
  EXPECT_NE(out.str().find(good.string()), std::string::npos) << "the next image is still detected";
}

}  // namespace
}  // namespace pointguard::perception
