// The ASL/EuRoC reader and writer: round trips, a real EuRoC camera pair, and one test per
// validation error (each message must name the file and, for csv files, the line).
#include "pointguard/datasets/euroc_dataset.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/calibration/sensor_yaml.h"
#include "support/scratch_dir.h"

namespace pointguard::datasets {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using testing::ScratchDir;

// An empty directory `name` in the test's scratch directory (removed when the test passes).
fs::path FreshDir(const ScratchDir& scratch, const std::string& name) {
  const fs::path dir = scratch / name;
  fs::create_directories(dir);
  return dir;
}

calibration::StereoRig SmallRig() {
  calibration::StereoRig rig;
  for (calibration::CameraModel* camera : {&rig.cam0, &rig.cam1}) {
    camera->width_px = 64;
    camera->height_px = 48;
    camera->fu = camera->fv = 50;
    camera->cu = 31.5;
    camera->cv = 23.5;
    camera->distortion = {-0.1, 0.01, 0.001, -0.0005};
  }
  rig.X_BC0.translation() = Eigen::Vector3d(0.1, 0.0325, 1.2);
  rig.X_BC1 = rig.X_BC0 * Eigen::Translation3d(0.065, 0, 0);
  rig.rate_hz = 10;
  return rig;
}

TargetsDescription TwoTargets() {
  return {"tag36h11", 0.08, {{3, Hand::kRight}, {7, Hand::kLeft}}};
}

cv::Mat Pattern(cv::Size size, int seed) {
  cv::Mat image(size, CV_8UC1);
  cv::RNG rng(static_cast<std::uint64_t>(seed));
  rng.fill(image, cv::RNG::UNIFORM, 0, 256);
  return image;
}

// Writes a 3-frame dataset with ground truth and returns its directory.
fs::path WriteSmallDataset(const ScratchDir& scratch, const std::string& name) {
  const fs::path dir = FreshDir(scratch, name);
  const calibration::StereoRig rig = SmallRig();
  EurocWriter writer(dir, rig, TwoTargets());
  for (int i = 0; i < 3; ++i) {
    const std::int64_t t_ns = 1'000'000'000 + i * 100'000'000LL;
    writer.Write(t_ns, Pattern({64, 48}, 2 * i), Pattern({64, 48}, 2 * i + 1));
    writer.WriteTruth({t_ns, 3, {0.5 + 0.1 * i, -0.2, 0.9}});
    writer.WriteTruth({t_ns, 7, {0.6, 0.2 + 1.0 / 3.0, 1.0}});
    CornerTruth corners{t_ns, 3, 0, Visibility::kOccluded, 0.25, {}};
    for (int k = 0; k < 4; ++k) corners.corners_px[static_cast<std::size_t>(k)] = {10.125 + k, 20.0 / 3};
    writer.WriteCorners(corners);
  }
  writer.Close();
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::trunc | std::ios::binary);
  out << text;
}

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void ReplaceInFile(const fs::path& path, const std::string& from, const std::string& to) {
  std::string text = ReadText(path);
  const std::size_t at = text.find(from);
  ASSERT_NE(at, std::string::npos) << "expected '" << from << "' in " << path;
  text.replace(at, from.size(), to);
  WriteText(path, text);
}

// Expects EurocReader(dir) to throw a message containing every one of `parts`.
void ExpectOpenError(const fs::path& dir, const std::vector<std::string>& parts) {
  try {
    EurocReader reader(dir);
    ADD_FAILURE() << "expected EurocReader(" << dir << ") to throw";
  } catch (const std::runtime_error& e) {
    for (const std::string& part : parts) EXPECT_THAT(e.what(), HasSubstr(part));
  }
}

TEST(EurocDataset, RoundTripKeepsImagesTimestampsAndGroundTruth) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "roundtrip");
  EurocReader reader(dir);
  ASSERT_EQ(reader.size(), 3u);
  ASSERT_TRUE(reader.targets().has_value());
  EXPECT_EQ(reader.targets()->tag_family, "tag36h11");
  EXPECT_EQ(reader.targets()->tag_size_m, 0.08);
  ASSERT_EQ(reader.targets()->targets.size(), 2u);
  EXPECT_EQ(reader.targets()->targets[1].id, 7);
  EXPECT_EQ(reader.targets()->targets[1].hand, Hand::kLeft);
  EXPECT_EQ(reader.rig().cam0.fu, 50);
  EXPECT_NEAR(reader.rig().BaselineM(), 0.065, 1e-12);

  StereoFrame frame;
  for (int i = 0; i < 3; ++i) {
    ASSERT_TRUE(reader.Next(frame));
    EXPECT_EQ(frame.index, static_cast<std::size_t>(i));
    EXPECT_EQ(frame.t_ns, 1'000'000'000 + i * 100'000'000LL);
    EXPECT_EQ(cv::norm(frame.left, Pattern({64, 48}, 2 * i), cv::NORM_INF), 0) << "left " << i;
    EXPECT_EQ(cv::norm(frame.right, Pattern({64, 48}, 2 * i + 1), cv::NORM_INF), 0) << "right " << i;
    EXPECT_EQ(frame.left_path.filename(), std::to_string(frame.t_ns) + ".png");
    const auto truth = reader.TruthAt(frame.t_ns);
    ASSERT_EQ(truth.size(), 2u);
    EXPECT_EQ(truth[0].p_BT, Eigen::Vector3d(0.5 + 0.1 * i, -0.2, 0.9)) << "exact round trip";
    EXPECT_EQ(truth[1].p_BT.y(), 0.2 + 1.0 / 3.0) << "shortest repr must read back exactly";
    const auto corners = reader.CornersAt(frame.t_ns);
    ASSERT_EQ(corners.size(), 1u);
    EXPECT_EQ(corners[0].visibility, Visibility::kOccluded);
    EXPECT_EQ(corners[0].visible_fraction, 0.25);
    EXPECT_EQ(corners[0].corners_px[2], Eigen::Vector2d(12.125, 20.0 / 3));
  }
  EXPECT_FALSE(reader.Next(frame));
  EXPECT_TRUE(reader.TruthAt(42).empty());

  reader.Seek(1);
  ASSERT_TRUE(reader.Next(frame));
  EXPECT_EQ(frame.index, 1u);
  EXPECT_EQ(reader.Read(2).t_ns, 1'200'000'000);
  EXPECT_THROW(reader.Read(3), std::out_of_range);
}

TEST(EurocDataset, OpensTheMav0FolderItselfToo) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "mav0");
  EXPECT_EQ(EurocReader(dir / "mav0").size(), 3u);
}

// EuRoC's own form: `%YAML:1.0` sensor files with comments (MH_01_easy's, as shipped),
// CRLF-free csv with the real header, 19-digit nanosecond names, no targets0.
const fs::path kEurocMh01 = fs::path(POINTGUARD_SOURCE_DIR) / "tests/data/euroc_mh01";

fs::path WriteEurocFixture(const ScratchDir& scratch, const std::string& name) {
  const fs::path dir = FreshDir(scratch, name);
  const std::vector<std::int64_t> stamps = {1403636579763555584, 1403636579813555456,
                                            1403636579863555584};
  int seed = 0;
  for (const char* camera : {"cam0", "cam1"}) {
    const fs::path cam = dir / "mav0" / camera;
    fs::create_directories(cam / "data");
    fs::copy_file(kEurocMh01 / camera / "sensor.yaml", cam / "sensor.yaml");
    std::string csv = "#timestamp [ns],filename\n";
    for (const std::int64_t t : stamps) {
      csv += std::to_string(t) + "," + std::to_string(t) + ".png\n";
      cv::imwrite((cam / "data" / (std::to_string(t) + ".png")).string(), Pattern({752, 480}, seed++));
    }
    WriteText(cam / "data.csv", csv);
  }
  return dir;
}

TEST(EurocDataset, ReadsARealEurocCameraPairWithoutTargets) {
  const ScratchDir scratch;
  const fs::path dir = WriteEurocFixture(scratch, "euroc");
  EurocReader reader(dir);
  EXPECT_EQ(reader.size(), 3u);
  EXPECT_FALSE(reader.targets().has_value());
  EXPECT_TRUE(reader.ground_truth().empty());
  EXPECT_EQ(reader.rig().cam0.width_px, 752);
  EXPECT_EQ(reader.rig().cam1.cu, 379.999);
  EXPECT_EQ(reader.rig().cam0.distortion[0], -0.28340811);
  EXPECT_NEAR(reader.rig().BaselineM(), 0.110, 0.001) << "EuRoC's stereo baseline is ~11 cm";
  StereoFrame frame;
  ASSERT_TRUE(reader.Next(frame));
  EXPECT_EQ(frame.t_ns, 1403636579763555584);
  EXPECT_EQ(frame.left.size(), cv::Size(752, 480));
  EXPECT_EQ(frame.left.type(), CV_8UC1);
}

TEST(EurocDataset, CrlfLinesAreAccepted) {
  const ScratchDir scratch;
  const fs::path dir = WriteEurocFixture(scratch, "crlf");
  const fs::path csv = dir / "mav0" / "cam1" / "data.csv";
  std::string text = ReadText(csv), crlf;
  for (const char c : text) crlf += (c == '\n') ? std::string("\r\n") : std::string(1, c);
  WriteText(csv, crlf);
  EXPECT_EQ(EurocReader(dir).size(), 3u);
}

TEST(EurocDataset, MissingImageNamesTheCsvLine) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "missing_image");
  fs::remove(dir / "mav0" / "cam0" / "data" / "1100000000.png");
  ExpectOpenError(dir, {"cam0/data.csv:3", "1100000000.png", "does not exist"});
}

TEST(EurocDataset, UnreadableImageNamesTheFileAndLine) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "unreadable_image");
  WriteText(dir / "mav0" / "cam1" / "data" / "1200000000.png", "not a png");
  EurocReader reader(dir);
  StereoFrame frame;
  ASSERT_TRUE(reader.Next(frame));
  ASSERT_TRUE(reader.Next(frame));
  try {
    reader.Next(frame);
    ADD_FAILURE() << "expected an error for the corrupt image";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cam1/data/1200000000.png"));
    EXPECT_THAT(e.what(), HasSubstr("cam1/data.csv:4"));
    EXPECT_THAT(e.what(), HasSubstr("cannot read"));
  }
}

TEST(EurocDataset, Cam1TimestampMissingFromCam0IsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "cam1_extra");
  const fs::path data = dir / "mav0" / "cam1" / "data";
  fs::copy_file(data / "1200000000.png", data / "1300000000.png");
  std::ofstream(dir / "mav0" / "cam1" / "data.csv", std::ios::app) << "1300000000,1300000000.png\n";
  ExpectOpenError(dir, {"cam1/data.csv:5", "1300000000", "missing from", "cam0/data.csv"});
}

TEST(EurocDataset, Cam0TimestampMissingFromCam1IsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "cam0_extra");
  ReplaceInFile(dir / "mav0" / "cam1" / "data.csv", "1100000000,1100000000.png\n", "");
  ExpectOpenError(dir, {"cam0/data.csv:3", "1100000000", "missing from", "cam1/data.csv"});
}

TEST(EurocDataset, NonMonotonicTimestampsAreAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "non_monotonic");
  // Swap the order of lines 3 and 4 of cam0/data.csv.
  ReplaceInFile(dir / "mav0" / "cam0" / "data.csv",
                "1100000000,1100000000.png\n1200000000,1200000000.png\n",
                "1200000000,1200000000.png\n1100000000,1100000000.png\n");
  ExpectOpenError(dir, {"cam0/data.csv:4", "1100000000 is not after 1200000000"});
}

TEST(EurocDataset, MalformedCsvLineNamesFileAndLine) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "bad_csv");
  ReplaceInFile(dir / "mav0" / "cam0" / "data.csv", "1100000000,", "11x0000000,");
  ExpectOpenError(dir, {"cam0/data.csv:3", "'11x0000000' is not an integer"});
}

TEST(EurocDataset, SensorYamlMissingFieldIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "yaml_missing");
  const fs::path yaml = dir / "mav0" / "cam1" / "sensor.yaml";
  std::string text = ReadText(yaml);
  const std::size_t at = text.find("intrinsics");
  ASSERT_NE(at, std::string::npos);
  text.erase(at, text.find('\n', at) - at + 1);
  WriteText(yaml, text);
  ExpectOpenError(dir, {"cam1/sensor.yaml", "intrinsics"});
}

TEST(EurocDataset, SensorYamlWrongMatrixSizeIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "yaml_matrix");
  ReplaceInFile(dir / "mav0" / "cam0" / "sensor.yaml", "rows: 4", "rows: 3");
  ExpectOpenError(dir, {"cam0/sensor.yaml", "T_BS"});
}

TEST(EurocDataset, SensorYamlNonFiniteValueIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "yaml_nan");
  const fs::path yaml = dir / "mav0" / "cam0" / "sensor.yaml";
  const std::string text = ReadText(yaml);
  const std::size_t at = text.find("intrinsics: [");
  ASSERT_NE(at, std::string::npos);
  const std::size_t value = at + std::string("intrinsics: [").size();
  WriteText(yaml, text.substr(0, value) + ".nan" + text.substr(text.find(',', value)));
  ExpectOpenError(dir, {"cam0/sensor.yaml", "intrinsics"});
}

TEST(EurocDataset, ImageSizeDifferentFromSensorYamlIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "image_size");
  cv::imwrite((dir / "mav0" / "cam0" / "data" / "1000000000.png").string(), Pattern({32, 48}, 0));
  EurocReader reader(dir);
  StereoFrame frame;
  try {
    reader.Next(frame);
    ADD_FAILURE() << "expected an image size error";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("cam0/data/1000000000.png"));
    EXPECT_THAT(e.what(), HasSubstr("cam0/data.csv:2"));
    EXPECT_THAT(e.what(), HasSubstr("32x48"));
    EXPECT_THAT(e.what(), HasSubstr("64x48"));
  }
}

TEST(EurocDataset, TargetsYamlErrorsNameTheField) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "targets_yaml");
  const fs::path yaml = dir / "mav0" / "targets0" / "sensor.yaml";
  ReplaceInFile(yaml, "hand: left", "hand: middle");
  ExpectOpenError(dir, {"targets0/sensor.yaml", "targets[1].hand", "'middle'"});
  ReplaceInFile(yaml, "hand: middle", "hand: left");
  ReplaceInFile(yaml, "id: 7", "id: 3");
  ExpectOpenError(dir, {"targets0/sensor.yaml", "targets[1].id", "appears twice"});
  ReplaceInFile(yaml, "id: 3, hand: left", "id: 900, hand: left");
  ExpectOpenError(dir, {"targets[1].id", "900 is not in tag36h11"});
  ReplaceInFile(yaml, "id: 900", "id: 7");
  ReplaceInFile(yaml, "tag_size: 0.08", "tag_size: -0.08");
  ExpectOpenError(dir, {"tag_size", "-0.08"});
}

// Two targets for one hand were accepted, and a run followed the wrong tag.
TEST(EurocDataset, TargetsYamlAllowsOneTargetPerHand) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "targets_hands");
  const fs::path yaml = dir / "mav0" / "targets0" / "sensor.yaml";
  ReplaceInFile(yaml, "id: 7, hand: left", "id: 7, hand: right");
  ExpectOpenError(dir, {"targets0/sensor.yaml: targets[1].hand: 'right' is already the hand of targets[0] (id 3)"});
  ReplaceInFile(yaml, "id: 7, hand: right", "id: 7, hand: left");
  ReplaceInFile(yaml, "id: 7, hand: left}\n", "id: 7, hand: left}\n  - {id: 9, hand: left}\n");
  ExpectOpenError(dir, {"targets0/sensor.yaml: targets[2].hand: 'left' is already the hand of targets[1] (id 7)"});
}

// A first timestamp of -5 was accepted, and a run then spanned 1.6e18 ns.
TEST(EurocDataset, NegativeTimestampIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "negative_time");
  ReplaceInFile(dir / "mav0" / "cam0" / "data.csv", "1000000000,1000000000.png", "-5,1000000000.png");
  ExpectOpenError(dir, {"cam0/data.csv:2: timestamp [ns]: -5 is negative"});
  const fs::path truth_dir = WriteSmallDataset(scratch, "negative_truth_time");
  ReplaceInFile(truth_dir / "mav0" / "targets0" / "data.csv", "1000000000,3,", "-5,3,");
  ExpectOpenError(truth_dir, {"targets0/data.csv:2: timestamp [ns]: -5 is negative"});
}

TEST(EurocDataset, GroundTruthForAnUnknownTargetIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "truth_id");
  ReplaceInFile(dir / "mav0" / "targets0" / "data.csv", "1100000000,7,", "1100000000,8,");
  ExpectOpenError(dir, {"targets0/data.csv:5", "id 8 is not a target"});
}

TEST(EurocDataset, GroundTruthOutOfOrderIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "truth_order");
  ReplaceInFile(dir / "mav0" / "targets0" / "data.csv", "1100000000,7,", "1000000000,7,");
  ExpectOpenError(dir, {"targets0/data.csv:5", "sorted by time"});
}

// Within one time any id order is valid (id 7 before id 3 was rejected as out of order).
TEST(EurocDataset, GroundTruthInAnyIdOrderWithinOneTimeIsAccepted) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "truth_id_order");
  const fs::path truth = dir / "mav0" / "targets0" / "data.csv";
  std::string text = ReadText(truth);
  const std::size_t row3 = text.find("1100000000,3,");
  const std::size_t row7 = text.find("1100000000,7,");
  const std::size_t end7 = text.find('\n', row7) + 1;
  ASSERT_LT(row3, row7);
  const std::string swapped = text.substr(row7, end7 - row7) + text.substr(row3, row7 - row3);
  text.replace(row3, end7 - row3, swapped);
  WriteText(truth, text);
  EurocReader reader(dir);
  const auto rows = reader.TruthAt(1'100'000'000);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].id, 7);
  EXPECT_EQ(rows[1].id, 3);
  EXPECT_DOUBLE_EQ(rows[1].p_BT.x(), 0.6);
  EXPECT_EQ(reader.TruthAt(1'000'000'000).size(), 2u);
  EXPECT_EQ(reader.TruthAt(1'200'000'000).size(), 2u);
}

TEST(EurocDataset, GroundTruthTwiceForOneTimeAndIdIsAnError) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "truth_twice");
  ReplaceInFile(dir / "mav0" / "targets0" / "data.csv", "1100000000,7,", "1100000000,3,");
  ExpectOpenError(dir, {"targets0/data.csv:5", "(1100000000, id 3) appears twice"});
  const fs::path corners = WriteSmallDataset(scratch, "corners_twice");
  ReplaceInFile(corners / "mav0" / "targets0" / "corners.csv", "1100000000,3,0,", "1000000000,3,0,");
  ExpectOpenError(corners, {"targets0/corners.csv:3", "(1000000000, id 3, camera 0) appears twice"});
}

// A byte-order mark before the header ('\ufeff#timestamp [ns]' is not an integer) is read as
// in YAML: skipped.
TEST(EurocDataset, Utf8ByteOrderMarkInCsvFilesIsAccepted) {
  const ScratchDir scratch;
  const fs::path dir = WriteSmallDataset(scratch, "bom");
  for (const char* file : {"cam0/data.csv", "cam1/data.csv", "targets0/data.csv", "targets0/corners.csv"}) {
    const fs::path path = dir / "mav0" / file;
    WriteText(path, "\xEF\xBB\xBF" + ReadText(path));
  }
  EurocReader reader(dir);
  EXPECT_EQ(reader.size(), 3u);
  EXPECT_EQ(reader.ground_truth().size(), 6u);
  EXPECT_EQ(reader.corner_truth().size(), 3u);
  // Only at the start of the file: a mark inside a row is still an error.
  ReplaceInFile(dir / "mav0" / "cam0" / "data.csv", "1100000000,", "\xEF\xBB\xBF" "1100000000,");
  ExpectOpenError(dir, {"cam0/data.csv:3", "is not an integer"});
}

TEST(EurocDataset, WriterRejectsNonIncreasingTimestampsAndWrongImages) {
  const ScratchDir scratch;
  const fs::path dir = FreshDir(scratch, "writer_checks");
  EurocWriter writer(dir, SmallRig());
  writer.Write(10, Pattern({64, 48}, 0), Pattern({64, 48}, 1));
  EXPECT_THROW(writer.Write(10, Pattern({64, 48}, 0), Pattern({64, 48}, 1)), std::invalid_argument);
  EXPECT_THROW(writer.Write(20, Pattern({32, 48}, 0), Pattern({64, 48}, 1)), std::invalid_argument);
  EXPECT_THROW(writer.WriteTruth({10, 0, {0, 0, 0}}), std::logic_error) << "no targets given";
}

TEST(EurocDataset, NotADatasetIsAnError) {
  const ScratchDir scratch;
  ExpectOpenError(FreshDir(scratch, "empty"), {"not an ASL/EuRoC dataset"});
}

}  // namespace
}  // namespace pointguard::datasets
