#include "pointguard/datasets/euroc_dataset.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>

#include "csv.h"
#include "pointguard/calibration/apriltag_family.h"
#include "pointguard/calibration/sensor_yaml.h"
#include "pointguard/calibration/yaml_merge_keys.h"
#include "pointguard/datasets/grey_image.h"

namespace pointguard::datasets {

namespace fs = std::filesystem;
using internal::CsvReader;
using internal::FormatDouble;

namespace {

constexpr std::string_view kCameraHeader = "#timestamp [ns],filename";
constexpr std::string_view kTruthHeader =
    "#timestamp [ns],id,p_BT_x [m],p_BT_y [m],p_BT_z [m]";
constexpr std::string_view kCornersHeader =
    "#timestamp [ns],id,camera,visibility,visible_fraction,u0 [px],v0 [px],u1 [px],v1 [px],"
    "u2 [px],v2 [px],u3 [px],v3 [px]";

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

struct CameraIndex {
  std::vector<std::int64_t> t_ns;
  std::vector<std::string> files;
  std::vector<int> lines;
};

// Column 0 of every data file: nanoseconds since the epoch, never negative (a negative first
// stamp made a run span 1.6e18 ns).
std::int64_t Timestamp(const CsvReader& csv) {
  const std::int64_t t_ns = csv.Int64(0, "timestamp [ns]");
  if (t_ns < 0) throw csv.Error("timestamp [ns]: " + std::to_string(t_ns) + " is negative");
  return t_ns;
}

// cam?/data.csv: strictly increasing timestamps, each naming an existing image.
CameraIndex ReadCameraCsv(const fs::path& camera_dir) {
  CameraIndex index;
  CsvReader csv(camera_dir / "data.csv");
  while (csv.Next()) {
    csv.ExpectFields(2, "timestamp [ns],filename");
    const std::int64_t t_ns = Timestamp(csv);
    if (!index.t_ns.empty() && t_ns <= index.t_ns.back()) {
      throw csv.Error("timestamp " + std::to_string(t_ns) + " is not after " +
                      std::to_string(index.t_ns.back()) + " (line " +
                      std::to_string(index.lines.back()) + "): timestamps must increase");
    }
    const std::string file(csv.Field(1));
    if (file.empty()) throw csv.Error("filename is empty");
    std::error_code error;
    if (!fs::is_regular_file(camera_dir / "data" / file, error)) {
      throw csv.Error("image " + (camera_dir / "data" / file).string() + " does not exist");
    }
    index.t_ns.push_back(t_ns);
    index.files.push_back(file);
    index.lines.push_back(csv.line());
  }
  return index;
}

// Both cameras must list the same timestamps (EuRoC's cameras are hardware-synchronised).
void CheckSameTimestamps(const fs::path& mav0, const CameraIndex& cam0, const CameraIndex& cam1) {
  const std::set<std::int64_t> t0(cam0.t_ns.begin(), cam0.t_ns.end());
  for (std::size_t i = 0; i < cam1.t_ns.size(); ++i) {
    if (!t0.contains(cam1.t_ns[i])) {
      throw std::runtime_error((mav0 / "cam1" / "data.csv").string() + ":" +
                               std::to_string(cam1.lines[i]) + ": timestamp " +
                               std::to_string(cam1.t_ns[i]) + " is missing from " +
                               (mav0 / "cam0" / "data.csv").string());
    }
  }
  const std::set<std::int64_t> t1(cam1.t_ns.begin(), cam1.t_ns.end());
  for (std::size_t i = 0; i < cam0.t_ns.size(); ++i) {
    if (!t1.contains(cam0.t_ns[i])) {
      throw std::runtime_error((mav0 / "cam0" / "data.csv").string() + ":" +
                               std::to_string(cam0.lines[i]) + ": timestamp " +
                               std::to_string(cam0.t_ns[i]) + " is missing from " +
                               (mav0 / "cam1" / "data.csv").string());
    }
  }
}

// Rows sorted by time; within one time any order of `key` (the id, or id and camera), each
// (t, key) once. `keys_at_t` holds the keys seen at the current time.
void CheckTruthOrder(const CsvReader& csv, std::int64_t t_ns, int key, std::string_view key_name,
                     std::optional<std::int64_t>& last_t_ns, std::set<int>& keys_at_t) {
  if (last_t_ns && t_ns < *last_t_ns) {
    throw csv.Error("timestamp " + std::to_string(t_ns) + " is before " +
                    std::to_string(*last_t_ns) + ": rows must be sorted by time");
  }
  if (!last_t_ns || t_ns != *last_t_ns) keys_at_t.clear();
  if (!keys_at_t.insert(key).second) {
    throw csv.Error("(" + std::to_string(t_ns) + ", " + std::string(key_name) +
                    ") appears twice");
  }
  last_t_ns = t_ns;
}

void CheckTarget(const CsvReader& csv, const TargetsDescription& targets, int id) {
  if (targets.Find(id) == nullptr) {
    throw csv.Error("id " + std::to_string(id) + " is not a target in targets0/sensor.yaml");
  }
}

std::vector<TargetPoint> ReadTruthCsv(const fs::path& path, const TargetsDescription& targets) {
  std::vector<TargetPoint> rows;
  std::optional<std::int64_t> last_t_ns;
  std::set<int> ids_at_t;
  CsvReader csv(path);
  while (csv.Next()) {
    csv.ExpectFields(5, kTruthHeader.substr(1));
    TargetPoint row;
    row.t_ns = Timestamp(csv);
    row.id = csv.Int(1, "id");
    row.p_BT = {csv.Double(2, "p_BT_x"), csv.Double(3, "p_BT_y"), csv.Double(4, "p_BT_z")};
    CheckTarget(csv, targets, row.id);
    CheckTruthOrder(csv, row.t_ns, row.id, "id " + std::to_string(row.id), last_t_ns, ids_at_t);
    rows.push_back(row);
  }
  return rows;
}

std::vector<CornerTruth> ReadCornersCsv(const fs::path& path, const TargetsDescription& targets) {
  std::vector<CornerTruth> rows;
  std::optional<std::int64_t> last_t_ns;
  std::set<int> keys_at_t;
  CsvReader csv(path);
  while (csv.Next()) {
    csv.ExpectFields(13, kCornersHeader.substr(1));
    CornerTruth row;
    row.t_ns = Timestamp(csv);
    row.id = csv.Int(1, "id");
    row.camera = csv.Int(2, "camera");
    if (row.camera != 0 && row.camera != 1) {
      throw csv.Error("camera: " + std::to_string(row.camera) + " is not 0 or 1");
    }
    const std::string field(csv.Field(3));
    try {
      row.visibility = ParseVisibility(field, "visibility");
    } catch (const std::invalid_argument& e) {
      throw csv.Error(e.what());
    }
    row.visible_fraction = csv.Double(4, "visible_fraction");
    if (row.visible_fraction < 0 || row.visible_fraction > 1) {
      throw csv.Error("visible_fraction: " + FormatDouble(row.visible_fraction) +
                      " is outside [0, 1]");
    }
    for (std::size_t k = 0; k < 4; ++k) {
      row.corners_px[k] = {csv.Double(5 + 2 * k, "u"), csv.Double(6 + 2 * k, "v")};
    }
    CheckTarget(csv, targets, row.id);
    CheckTruthOrder(csv, row.t_ns, 2 * row.id + row.camera,
                    "id " + std::to_string(row.id) + ", camera " + std::to_string(row.camera),
                    last_t_ns, keys_at_t);
    rows.push_back(row);
  }
  return rows;
}

std::ofstream OpenCsv(const fs::path& path, std::string_view header) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << header << '\n' << std::flush;
  return out;
}

// After every row: a process killed mid-run leaves whole rows, never an empty file beside its
// images or half a line.
void CheckWritten(std::ofstream& out, const fs::path& path) {
  out.flush();
  if (!out) throw std::runtime_error(path.string() + ": write failed");
}

template <typename Row>
std::span<const Row> RowsAt(const std::vector<Row>& rows, std::int64_t t_ns) {
  const auto [first, last] = std::equal_range(
      rows.begin(), rows.end(), t_ns,
      [](const auto& a, const auto& b) {
        if constexpr (std::is_same_v<std::decay_t<decltype(a)>, std::int64_t>) {
          return a < b.t_ns;
        } else {
          return a.t_ns < b;
        }
      });
  return {rows.data() + (first - rows.begin()), static_cast<std::size_t>(last - first)};
}

}  // namespace

std::string_view HandName(Hand hand) { return hand == Hand::kRight ? "right" : "left"; }

Hand ParseHand(std::string_view name, std::string_view context) {
  if (name == "right") return Hand::kRight;
  if (name == "left") return Hand::kLeft;
  throw std::invalid_argument(std::string(context) + ": '" + std::string(name) +
                              "' is not a hand (right, left)");
}

std::string_view VisibilityName(Visibility visibility) {
  switch (visibility) {
    case Visibility::kVisible: return "visible";
    case Visibility::kOccluded: return "occluded";
    case Visibility::kOutOfView: return "out_of_view";
  }
  return "out_of_view";
}

Visibility ParseVisibility(std::string_view name, std::string_view context) {
  if (name == "visible") return Visibility::kVisible;
  if (name == "occluded") return Visibility::kOccluded;
  if (name == "out_of_view") return Visibility::kOutOfView;
  throw std::invalid_argument(std::string(context) + ": '" + std::string(name) +
                              "' is not a visibility (visible, occluded, out_of_view)");
}

const TargetSpec* TargetsDescription::Find(int id) const {
  for (const TargetSpec& target : targets) {
    if (target.id == id) return &target;
  }
  return nullptr;
}

TargetsDescription ReadTargetsYaml(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open");
  std::stringstream text;
  text << in.rdbuf();
  std::string content = text.str();
  // OpenCV-style `%YAML:1.0` first lines are not YAML 1.2; drop them as calibration does.
  if (content.rfind("%YAML:", 0) == 0) content.erase(0, content.find('\n'));
  const std::string file = path.string();
  YAML::Node root;
  try {
    root = YAML::Load(content);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  calibration::RejectYamlMergeKeys(root, file);
  if (!root.IsMap()) throw std::runtime_error(file + ": expected a map at the top level");
  const auto required = [&](const YAML::Node& node, const std::string& key,
                            const std::string& field) {
    const YAML::Node value = node[key];
    if (!value) throw std::runtime_error(file + ": " + field + ": missing");
    return value;
  };
  const auto scalar = [&]<typename T>(const YAML::Node& node, const std::string& field, T*) {
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      throw std::runtime_error(file + ": " + field + ": " + calibration::QuoteYamlScalar(YAML::Dump(node)) +
                               " is not a valid value");
    }
  };

  TargetsDescription targets;
  targets.tag_family = scalar(required(root, "tag_family", "tag_family"), "tag_family",
                              static_cast<std::string*>(nullptr));
  std::optional<calibration::TagFamily> family;
  try {
    family.emplace(targets.tag_family);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  targets.tag_size_m = scalar(required(root, "tag_size", "tag_size"), "tag_size",
                              static_cast<double*>(nullptr));
  if (!std::isfinite(targets.tag_size_m) || targets.tag_size_m <= 0) {
    throw std::runtime_error(file + ": tag_size: " + FormatDouble(targets.tag_size_m) +
                             " is not a positive length [m]");
  }
  const YAML::Node list = required(root, "targets", "targets");
  if (!list.IsSequence()) throw std::runtime_error(file + ": targets: expected a sequence");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string field = "targets[" + std::to_string(i) + "]";
    const YAML::Node entry = list[i];
    if (!entry.IsMap()) throw std::runtime_error(file + ": " + field + ": expected {id, hand}");
    TargetSpec target;
    target.id = scalar(required(entry, "id", field + ".id"), field + ".id",
                       static_cast<int*>(nullptr));
    if (target.id < 0 || target.id >= family->size()) {
      throw std::runtime_error(file + ": " + field + ".id: " + std::to_string(target.id) +
                               " is not in " + targets.tag_family + " (0.." +
                               std::to_string(family->size() - 1) + ")");
    }
    if (targets.Find(target.id) != nullptr) {
      throw std::runtime_error(file + ": " + field + ".id: " + std::to_string(target.id) +
                               " appears twice");
    }
    const std::string hand = scalar(required(entry, "hand", field + ".hand"), field + ".hand",
                                    static_cast<std::string*>(nullptr));
    try {
      target.hand = ParseHand(hand, field + ".hand");
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(file + ": " + e.what());
    }
    // Each hand follows one tag: a second one for the same hand would be followed instead.
    for (std::size_t j = 0; j < targets.targets.size(); ++j) {
      if (targets.targets[j].hand != target.hand) continue;
      throw std::runtime_error(file + ": " + field + ".hand: '" + hand + "' is already the hand of targets[" +
                               std::to_string(j) + "] (id " + std::to_string(targets.targets[j].id) +
                               "); one target per hand");
    }
    targets.targets.push_back(target);
  }
  return targets;
}

void WriteTargetsYaml(const fs::path& path, const TargetsDescription& targets) {
  std::ofstream out(path, std::ios::trunc);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  out << "sensor_type: targets\n"
      << "comment: AprilTag-marked targets; tag_size is the outer black edge [m]\n"
      << "tag_family: " << targets.tag_family << '\n'
      << "tag_size: " << FormatDouble(targets.tag_size_m) << '\n'
      << "targets:\n";
  for (const TargetSpec& target : targets.targets) {
    out << "  - {id: " << target.id << ", hand: " << HandName(target.hand) << "}\n";
  }
  CheckWritten(out, path);
}

// ---------------------------------------------------------------------------------------------
// EurocReader

EurocReader::EurocReader(const fs::path& dir) {
  std::error_code error;
  mav0_ = fs::is_directory(dir / "mav0", error) ? dir / "mav0" : dir;
  if (!fs::is_directory(mav0_ / "cam0", error) || !fs::is_directory(mav0_ / "cam1", error)) {
    throw std::runtime_error(dir.string() +
                             ": not an ASL/EuRoC dataset (expected mav0/cam0 and mav0/cam1)");
  }
  rig_ = calibration::ReadStereoRig(mav0_ / "cam0" / "sensor.yaml", mav0_ / "cam1" / "sensor.yaml");

  const CameraIndex cam0 = ReadCameraCsv(mav0_ / "cam0");
  const CameraIndex cam1 = ReadCameraCsv(mav0_ / "cam1");
  CheckSameTimestamps(mav0_, cam0, cam1);
  t_ns_ = cam0.t_ns;
  left_files_ = cam0.files;
  left_lines_ = cam0.lines;
  right_files_ = cam1.files;
  right_lines_ = cam1.lines;

  const fs::path targets_dir = mav0_ / "targets0";
  if (fs::exists(targets_dir / "sensor.yaml", error)) {
    targets_ = ReadTargetsYaml(targets_dir / "sensor.yaml");
    if (fs::exists(targets_dir / "data.csv", error)) {
      truth_ = ReadTruthCsv(targets_dir / "data.csv", *targets_);
    }
    if (fs::exists(targets_dir / "corners.csv", error)) {
      corners_ = ReadCornersCsv(targets_dir / "corners.csv", *targets_);
    }
  }
}

void EurocReader::CheckFrameGaps(std::int64_t max_gap_ns, std::int64_t until_ns, std::string_view why) const {
  for (std::size_t i = 1; i < t_ns_.size() && t_ns_[i] < until_ns; ++i) {
    const std::int64_t gap_ns = t_ns_[i] - t_ns_[i - 1];
    if (gap_ns <= max_gap_ns) continue;
    throw std::runtime_error((mav0_ / "cam0" / "data.csv").string() + ":" + std::to_string(left_lines_[i]) +
                             ": timestamp " + std::to_string(t_ns_[i]) + " is " + FormatDouble(1e-9 * static_cast<double>(gap_ns)) +
                             " s after the previous frame (line " + std::to_string(left_lines_[i - 1]) + "), over " +
                             FormatDouble(1e-9 * static_cast<double>(max_gap_ns)) + " s: " + std::string(why));
  }
}

std::span<const TargetPoint> EurocReader::TruthAt(std::int64_t t_ns) const {
  return RowsAt(truth_, t_ns);
}

std::span<const CornerTruth> EurocReader::CornersAt(std::int64_t t_ns) const {
  return RowsAt(corners_, t_ns);
}

void EurocReader::ReadInto(std::size_t index, StereoFrame& frame) const {
  frame.t_ns = t_ns_[index];
  frame.index = index;
  frame.left_path = mav0_ / "cam0" / "data" / left_files_[index];
  frame.right_path = mav0_ / "cam1" / "data" / right_files_[index];
  // Into the frame's own buffers: a caller that reads frame after frame into one StereoFrame
  // (and keeps no other reference to its images) decodes without allocating.
  const auto load = [&](const fs::path& path, int camera, int line,
                        const calibration::CameraModel& model, cv::Mat& image) {
    const auto where = [&] {
      return path.string() + " (" + (mav0_ / ("cam" + std::to_string(camera)) / "data.csv").string() + ":" +
             std::to_string(line) + ")";
    };
    if (!ReadGreyImage(path, image)) throw std::runtime_error(where() + ": cannot read the image");
    const cv::Size expected(model.width_px, model.height_px);
    if (image.size() != expected) {
      throw std::runtime_error(where() + ": image is " + SizeText(image.size()) + ", cam" +
                               std::to_string(camera) + "/sensor.yaml resolution is " +
                               SizeText(expected));
    }
  };
  load(frame.left_path, 0, left_lines_[index], rig_.cam0, frame.left);
  load(frame.right_path, 1, right_lines_[index], rig_.cam1, frame.right);
}

bool EurocReader::Next(StereoFrame& frame) {
  if (next_ >= t_ns_.size()) return false;
  ReadInto(next_, frame);
  ++next_;
  return true;
}

StereoFrame EurocReader::Read(std::size_t index) const {
  if (index >= t_ns_.size()) {
    throw std::out_of_range(mav0_.string() + ": frame " + std::to_string(index) + " of " +
                            std::to_string(t_ns_.size()));
  }
  StereoFrame frame;
  ReadInto(index, frame);
  return frame;
}

void EurocReader::Seek(std::size_t index) { next_ = std::min(index, t_ns_.size()); }

// ---------------------------------------------------------------------------------------------
// EurocWriter

EurocWriter::EurocWriter(const fs::path& dir, const calibration::StereoRig& rig,
                         const std::optional<TargetsDescription>& targets)
    : mav0_(dir / "mav0"),
      size0_(rig.cam0.width_px, rig.cam0.height_px),
      size1_(rig.cam1.width_px, rig.cam1.height_px),
      has_targets_(targets.has_value()),
      // zlib level 1 with Huffman coding only: the fastest setting that still compresses
      // (camera images have little that LZ77 matches; measured smaller than the default).
      png_params_{cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY,
                  cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY} {
  for (const char* camera : {"cam0", "cam1"}) {
    std::error_code error;
    fs::create_directories(mav0_ / camera / "data", error);
    if (error) {
      throw std::runtime_error((mav0_ / camera / "data").string() + ": " + error.message());
    }
  }
  calibration::WriteStereoRig(mav0_ / "cam0" / "sensor.yaml", mav0_ / "cam1" / "sensor.yaml", rig);
  cam0_csv_ = OpenCsv(mav0_ / "cam0" / "data.csv", kCameraHeader);
  cam1_csv_ = OpenCsv(mav0_ / "cam1" / "data.csv", kCameraHeader);
  if (targets) {
    std::error_code error;
    fs::create_directories(mav0_ / "targets0", error);
    if (error) throw std::runtime_error((mav0_ / "targets0").string() + ": " + error.message());
    WriteTargetsYaml(mav0_ / "targets0" / "sensor.yaml", *targets);
    truth_csv_ = OpenCsv(mav0_ / "targets0" / "data.csv", kTruthHeader);
    corners_csv_ = OpenCsv(mav0_ / "targets0" / "corners.csv", kCornersHeader);
  }
}

EurocWriter::~EurocWriter() {
  try {
    Close();
  } catch (const std::exception&) {
    // A destructor must not throw; callers who care call Close() themselves.
  }
}

void EurocWriter::Write(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right) {
  if (last_t_ns_ && t_ns <= *last_t_ns_) {
    throw std::invalid_argument(mav0_.string() + ": frame timestamp " + std::to_string(t_ns) +
                                " is not after " + std::to_string(*last_t_ns_));
  }
  const auto write = [&](const cv::Mat& image, const cv::Size& size, const char* camera,
                         std::ofstream& csv) {
    if (image.type() != CV_8UC1 || image.size() != size) {
      throw std::invalid_argument(std::string(camera) + " image is " + SizeText(image.size()) +
                                  " of type " + std::to_string(image.type()) + ", expected " +
                                  SizeText(size) + " CV_8UC1");
    }
    const std::string name = std::to_string(t_ns) + ".png";
    const fs::path path = mav0_ / camera / "data" / name;
    if (!cv::imwrite(path.string(), image, png_params_)) {
      throw std::runtime_error(path.string() + ": cannot write the image");
    }
    csv << t_ns << ',' << name << '\n';
    CheckWritten(csv, mav0_ / camera / "data.csv");
  };
  write(left, size0_, "cam0", cam0_csv_);
  write(right, size1_, "cam1", cam1_csv_);
  last_t_ns_ = t_ns;
  ++frames_;
}

void EurocWriter::WriteTruth(const TargetPoint& point) {
  if (!has_targets_) throw std::logic_error("EurocWriter: ground truth needs a targets description");
  truth_csv_ << point.t_ns << ',' << point.id << ',' << FormatDouble(point.p_BT.x()) << ','
             << FormatDouble(point.p_BT.y()) << ',' << FormatDouble(point.p_BT.z()) << '\n';
  CheckWritten(truth_csv_, mav0_ / "targets0" / "data.csv");
}

void EurocWriter::WriteCorners(const CornerTruth& corners) {
  if (!has_targets_) throw std::logic_error("EurocWriter: ground truth needs a targets description");
  corners_csv_ << corners.t_ns << ',' << corners.id << ',' << corners.camera << ','
               << VisibilityName(corners.visibility) << ','
               << FormatDouble(corners.visible_fraction);
  for (const Eigen::Vector2d& corner : corners.corners_px) {
    corners_csv_ << ',' << FormatDouble(corner.x()) << ',' << FormatDouble(corner.y());
  }
  corners_csv_ << '\n';
  CheckWritten(corners_csv_, mav0_ / "targets0" / "corners.csv");
}

void EurocWriter::Close() {
  const auto close = [](std::ofstream& out, const fs::path& path) {
    if (!out.is_open()) return;
    out.flush();
    CheckWritten(out, path);
    out.close();
  };
  close(cam0_csv_, mav0_ / "cam0" / "data.csv");
  close(cam1_csv_, mav0_ / "cam1" / "data.csv");
  close(truth_csv_, mav0_ / "targets0" / "data.csv");
  close(corners_csv_, mav0_ / "targets0" / "corners.csv");
}

}  // namespace pointguard::datasets
