#pragma once
// Stereo datasets in the ASL/EuRoC layout (docs/architecture.md "Files"):
//
//   DATASET/mav0/cam0/sensor.yaml        camera in B, intrinsics, radial-tangential distortion
//   DATASET/mav0/cam0/data.csv           "#timestamp [ns],filename"
//   DATASET/mav0/cam0/data/<t_ns>.png
//   DATASET/mav0/cam1/...                same layout, same timestamps
//   DATASET/mav0/targets0/sensor.yaml    tag_family, tag_size [m], targets [{id, hand}]  (optional)
//   DATASET/mav0/targets0/data.csv       "#timestamp [ns],id,p_BT_x [m],p_BT_y [m],p_BT_z [m]"
//   DATASET/mav0/targets0/corners.csv    per camera: visibility and true corner pixels (optional)
//
// A real EuRoC sequence (no targets0) reads as it is. Images are streamed one stereo pair at
// a time; only the index (timestamps, file names) and the ground truth are held in memory.
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "pointguard/calibration/camera_model.h"

namespace pointguard::datasets {

// Which of the robot's hands points at a target.
enum class Hand { kRight, kLeft };
std::string_view HandName(Hand hand);  // "right" | "left"
// Parses "right" | "left"; throws std::invalid_argument naming `context` and the value otherwise.
Hand ParseHand(std::string_view name, std::string_view context);

struct TargetSpec {
  int id = 0;  // AprilTag id in tag_family
  Hand hand = Hand::kRight;
};

// targets0/sensor.yaml. Invariant: ids are unique and in the family.
struct TargetsDescription {
  std::string tag_family = "tag36h11";
  double tag_size_m = 0;  // edge of the outer black border [m]
  std::vector<TargetSpec> targets;

  const TargetSpec* Find(int id) const;  // nullptr when the id is not a target
};

// One row of targets0/data.csv: the true target (tag centre) position.
struct TargetPoint {
  std::int64_t t_ns = 0;
  int id = 0;
  Eigen::Vector3d p_BT = Eigen::Vector3d::Zero();  // [m]
};

// Whether a target can be seen by one camera.
enum class Visibility {
  kVisible,    // all four corners in the image, in front, facing the camera, nothing in front
  kOccluded,   // in view, but part of the tag's black square is hidden behind something nearer
  kOutOfView,  // a corner outside the image or behind the camera, or the tag faces away
};
std::string_view VisibilityName(Visibility visibility);  // "visible" | "occluded" | "out_of_view"
Visibility ParseVisibility(std::string_view name, std::string_view context);

// One row of targets0/corners.csv: what one camera sees of one target.
// Invariant: corners_px are the projections of the black border's corners in libapriltag's
// order (tag frame (-1,+1), (+1,+1), (+1,-1), (-1,-1) with x along bitmap columns and y
// along bitmap rows: counter-clockwise in the image), whatever the visibility; pixel centres
// are at integer coordinates (OpenCV's and CameraModel's convention; libapriltag's
// apriltag_detection_t::p puts them at +0.5, so its corners are these plus (0.5, 0.5)).
// visible_fraction in [0, 1] is the share of
// the black square's pixels where the tag is the nearest surface.
struct CornerTruth {
  std::int64_t t_ns = 0;
  int id = 0;
  int camera = 0;  // 0 = cam0 (left), 1 = cam1 (right)
  Visibility visibility = Visibility::kOutOfView;
  double visible_fraction = 0;
  std::array<Eigen::Vector2d, 4> corners_px{};
};

// One stereo pair. left/right are 8-bit greyscale (CV_8UC1) images of the sizes in the rig.
struct StereoFrame {
  std::int64_t t_ns = 0;
  std::size_t index = 0;  // position in the sequence, 0-based
  cv::Mat left, right;
  std::filesystem::path left_path, right_path;
};

// Opens and validates a dataset; then streams its frames in time order.
// Every error is a std::runtime_error naming the file (and its line, for csv files):
// a missing or malformed sensor.yaml (calibration's reader), a malformed csv line, a
// non-monotonic timestamp, a cam0/cam1 timestamp without its partner, a missing image file
// (checked on open), and on Next() an unreadable image or one whose size differs from the
// sensor.yaml resolution.
class EurocReader {
 public:
  // `dir` is DATASET or DATASET/mav0.
  explicit EurocReader(const std::filesystem::path& dir);

  const std::filesystem::path& root() const { return mav0_; }  // DATASET/mav0
  const calibration::StereoRig& rig() const { return rig_; }
  // Present when targets0/sensor.yaml exists.
  const std::optional<TargetsDescription>& targets() const { return targets_; }

  std::size_t size() const { return t_ns_.size(); }
  const std::vector<std::int64_t>& timestamps_ns() const { return t_ns_; }

  // Throws std::runtime_error naming cam0/data.csv and its line at the first frame before
  // `until_ns` that comes more than `max_gap_ns` after its predecessor. A run steps its
  // 200 Hz loop through every gap: an hour between two frames was a 3600 s run.
  void CheckFrameGaps(std::int64_t max_gap_ns, std::int64_t until_ns, std::string_view why) const;

  // Ground truth, sorted by time; within one time, in file order. Empty when the dataset has none.
  const std::vector<TargetPoint>& ground_truth() const { return truth_; }
  const std::vector<CornerTruth>& corner_truth() const { return corners_; }
  // The rows at exactly t_ns (empty when none).
  std::span<const TargetPoint> TruthAt(std::int64_t t_ns) const;
  std::span<const CornerTruth> CornersAt(std::int64_t t_ns) const;

  // Reads the next stereo pair into `frame`; false after the last.
  bool Next(StereoFrame& frame);
  // Reads frame `index` (random access; does not move the stream). Throws std::out_of_range.
  StereoFrame Read(std::size_t index) const;
  // Restarts the stream at frame `index` (0 = the beginning).
  void Seek(std::size_t index);

 private:
  void ReadInto(std::size_t index, StereoFrame& frame) const;

  std::filesystem::path mav0_;
  calibration::StereoRig rig_;
  std::optional<TargetsDescription> targets_;
  std::vector<std::int64_t> t_ns_;
  std::vector<std::string> left_files_, right_files_;  // relative to cam0/data, cam1/data
  std::vector<int> left_lines_, right_lines_;          // data.csv line of each frame (1-based)
  std::vector<TargetPoint> truth_;
  std::vector<CornerTruth> corners_;
  std::size_t next_ = 0;
};

// Writes a dataset in the same layout. Frames must come in strictly increasing time.
// Images are written as PNG named <t_ns>.png; csv files are flushed by Close() (or the
// destructor). Throws std::runtime_error naming the path when a file cannot be written.
class EurocWriter {
 public:
  // Creates DIR/mav0/{cam0,cam1}/data (and targets0 when `targets` is given) and writes the
  // sensor.yaml files. An existing dataset in DIR is overwritten file by file, not deleted.
  EurocWriter(const std::filesystem::path& dir, const calibration::StereoRig& rig,
              const std::optional<TargetsDescription>& targets = std::nullopt);
  ~EurocWriter();
  EurocWriter(const EurocWriter&) = delete;
  EurocWriter& operator=(const EurocWriter&) = delete;

  // left/right: CV_8UC1 images of the rig's resolution.
  void Write(std::int64_t t_ns, const cv::Mat& left, const cv::Mat& right);
  // Ground truth rows (need targets); write them after the frame with the same t_ns.
  void WriteTruth(const TargetPoint& point);
  void WriteCorners(const CornerTruth& corners);
  void Close();

  const std::filesystem::path& root() const { return mav0_; }
  std::size_t size() const { return frames_; }

 private:
  std::filesystem::path mav0_;
  cv::Size size0_, size1_;
  bool has_targets_ = false;
  std::ofstream cam0_csv_, cam1_csv_, truth_csv_, corners_csv_;
  std::optional<std::int64_t> last_t_ns_;
  std::size_t frames_ = 0;
  std::vector<int> png_params_;
};

// targets0/sensor.yaml on its own (the reader and writer use these).
TargetsDescription ReadTargetsYaml(const std::filesystem::path& path);
void WriteTargetsYaml(const std::filesystem::path& path, const TargetsDescription& targets);

}  // namespace pointguard::datasets
