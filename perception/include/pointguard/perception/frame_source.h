#pragma once
// Sources of timestamped stereo frames: a recorded dataset, live cameras (or anything
// cv::VideoCapture opens), and the simulator's renderer in the loop.
//
// Contract: Next() never blocks forever and never throws for a bad frame. It returns
//   kFrame    a valid pair (CV_8UC1 images of the rig's resolutions, increasing t_ns);
//   kDropped  this pair could not be delivered; last_error() says why; call again;
//   kEnd      no more frames; last_error() is empty for a normal end and says why otherwise.
// Set-up errors (a dataset or a camera that cannot be opened) throw std::runtime_error from
// the constructor, naming the input.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/videoio.hpp>

#include "pointguard/calibration/camera_model.h"
#include "pointguard/datasets/euroc_dataset.h"

namespace pointguard::perception {

enum class FrameStatus { kFrame, kDropped, kEnd };

class StereoFrameSource {
 public:
  virtual ~StereoFrameSource() = default;
  virtual FrameStatus Next(datasets::StereoFrame& frame) = 0;
  virtual const calibration::StereoRig& rig() const = 0;
  virtual std::string description() const = 0;
  // Frames the source expects to deliver in all (nullopt: unknown, e.g. a live camera).
  virtual std::optional<std::size_t> size() const { return std::nullopt; }

  const std::string& last_error() const { return last_error_; }
  std::size_t delivered() const { return delivered_; }
  std::size_t dropped() const { return dropped_; }

 protected:
  FrameStatus Deliver() {
    ++delivered_;
    last_error_.clear();
    return FrameStatus::kFrame;
  }
  FrameStatus Drop(std::string why) {
    ++dropped_;
    last_error_ = std::move(why);
    return FrameStatus::kDropped;
  }
  FrameStatus End(std::string why = {}) {
    last_error_ = std::move(why);
    return FrameStatus::kEnd;
  }

 private:
  std::string last_error_;
  std::size_t delivered_ = 0, dropped_ = 0;
};

// An ASL/EuRoC dataset (datasets::EurocReader). An unreadable image or one of the wrong
// size drops that frame and the run goes on.
class DatasetFrameSource final : public StereoFrameSource {
 public:
  explicit DatasetFrameSource(const std::filesystem::path& dir);
  FrameStatus Next(datasets::StereoFrame& frame) override;
  const calibration::StereoRig& rig() const override { return reader_.rig(); }
  std::string description() const override;
  std::optional<std::size_t> size() const override { return reader_.size(); }
  const datasets::EurocReader& reader() const { return reader_; }

 private:
  datasets::EurocReader reader_;
  std::size_t next_ = 0;
};

// Live or recorded video through cv::VideoCapture. Each input is a device index ("0"), a
// device path, a video file, an image-sequence pattern ("frames/%04d.png"), a URL, or a
// GStreamer pipeline (anything containing '!', ending in appsink).
struct CameraSourceSettings {
  std::string left;           // cam0 input, or both eyes side by side when side_by_side
  std::string right;          // cam1 input (empty when side_by_side)
  bool side_by_side = false;  // `left` delivers [cam0 | cam1] in one image, split in half
  calibration::StereoRig rig;  // the calibration of the pair (cam0/cam1 sensor.yaml)
  double rate_hz = 0;          // requested frame rate (0: the input's own)
  // Consecutive failed reads after which the source gives up (kEnd with the reason).
  int max_consecutive_failures = 5;
  double read_timeout_s = 2.0;  // per read, where the backend supports a timeout
  // Timestamps: the steady clock at capture for devices, URLs and pipelines; frame index /
  // rate for files and image sequences (so recordings replay deterministically).
  std::function<std::int64_t()> now_ns;  // empty: std::chrono::steady_clock
};

// "L,R" (two inputs), "L_PIPELINE || R_PIPELINE" (GStreamer caps have commas) or
// "sbs:INPUT" (one side-by-side input); throws std::invalid_argument naming the spec otherwise. Fills left/right/side_by_side of `settings`.
void ParseCameraSpec(const std::string& spec, CameraSourceSettings& settings);

class CameraFrameSource final : public StereoFrameSource {
 public:
  // Throws std::runtime_error naming the input when a camera cannot be opened.
  explicit CameraFrameSource(CameraSourceSettings settings);
  FrameStatus Next(datasets::StereoFrame& frame) override;
  const calibration::StereoRig& rig() const override { return settings_.rig; }
  std::string description() const override;

 private:
  struct Eye {
    std::string input;
    cv::VideoCapture capture;
    bool recorded = false;  // a file or image sequence: timestamps from the frame index
    int failures = 0;       // consecutive
  };
  bool Read(Eye& eye, cv::Mat& grey);
  static void Open(Eye& eye, const CameraSourceSettings& settings);

  CameraSourceSettings settings_;
  Eye eyes_[2];
  std::size_t reads_ = 0;
  std::int64_t last_t_ns_ = 0;
  cv::Mat raw_[2];
};

// The simulator in the loop: `render(t_ns, left, right)` draws the pair the rig sees at t_ns
// (CV_8UC1, the rig's resolutions) and returns false when the simulation is over.
using StereoRenderFunction =
    std::function<bool(std::int64_t t_ns, cv::Mat& left, cv::Mat& right)>;

class SimFrameSource final : public StereoFrameSource {
 public:
  // Frames at start_ns + i / rig.rate_hz for i < max_frames (0: until render returns false).
  SimFrameSource(const calibration::StereoRig& rig, StereoRenderFunction render,
                 std::int64_t start_ns = 0, std::size_t max_frames = 0);
  FrameStatus Next(datasets::StereoFrame& frame) override;
  const calibration::StereoRig& rig() const override { return rig_; }
  std::string description() const override { return "simulated stereo camera"; }
  std::optional<std::size_t> size() const override;

 private:
  calibration::StereoRig rig_;
  StereoRenderFunction render_;
  std::int64_t start_ns_;
  std::size_t max_frames_, next_ = 0;
};

// The source named by a command line: a dataset directory.
std::unique_ptr<StereoFrameSource> OpenDataset(const std::filesystem::path& dir);

}  // namespace pointguard::perception
