#include "pointguard/perception/frame_source.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace pointguard::perception {
namespace {

std::string SizeText(const cv::Size& size) {
  return std::to_string(size.width) + "x" + std::to_string(size.height);
}

bool IsDeviceIndex(const std::string& input) {
  return !input.empty() && input.size() < 4 &&
         std::all_of(input.begin(), input.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string Trim(const std::string& text) {
  const std::size_t first = text.find_first_not_of(" \t");
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(" \t") - first + 1);
}

bool IsPipeline(const std::string& input) { return input.find('!') != std::string::npos; }

bool IsRecording(const std::string& input) {
  if (IsDeviceIndex(input) || IsPipeline(input) || input.find("://") != std::string::npos ||
      input.rfind("/dev/", 0) == 0) {
    return false;
  }
  return true;  // a file or an image-sequence pattern
}

// To CV_8UC1 of `expected` size, or an explanation.
std::optional<std::string> ToGrey(const cv::Mat& raw, const cv::Size& expected, cv::Mat& grey) {
  if (raw.empty()) return "an empty image";
  if (raw.channels() == 1) {
    raw.convertTo(grey, CV_8UC1);
  } else if (raw.channels() == 3) {
    cv::cvtColor(raw, grey, cv::COLOR_BGR2GRAY);
  } else if (raw.channels() == 4) {
    cv::cvtColor(raw, grey, cv::COLOR_BGRA2GRAY);
  } else {
    return "an image of " + std::to_string(raw.channels()) + " channels";
  }
  if (grey.size() != expected) {
    return "an image of " + SizeText(grey.size()) + " where the calibration says " +
           SizeText(expected);
  }
  return std::nullopt;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

DatasetFrameSource::DatasetFrameSource(const std::filesystem::path& dir) : reader_(dir) {}

FrameStatus DatasetFrameSource::Next(datasets::StereoFrame& frame) {
  if (next_ >= reader_.size()) return End();
  const std::size_t index = next_++;
  try {
    frame = reader_.Read(index);
  } catch (const std::exception& e) {
    return Drop(e.what());
  }
  return Deliver();
}

std::string DatasetFrameSource::description() const {
  return "dataset " + reader_.root().string();
}

std::unique_ptr<StereoFrameSource> OpenDataset(const std::filesystem::path& dir) {
  return std::make_unique<DatasetFrameSource>(dir);
}

// ---------------------------------------------------------------------------------------------

void ParseCameraSpec(const std::string& spec, CameraSourceSettings& settings) {
  if (spec.rfind("sbs:", 0) == 0 && spec.size() > 4) {
    settings.left = spec.substr(4);
    settings.right.clear();
    settings.side_by_side = true;
    return;
  }
  // GStreamer caps contain commas of their own: two pipelines are separated by "||".
  const std::size_t bars = spec.find("||");
  if (bars != std::string::npos) {
    settings.left = Trim(spec.substr(0, bars));
    settings.right = Trim(spec.substr(bars + 2));
    settings.side_by_side = false;
    if (!settings.left.empty() && !settings.right.empty()) return;
  }
  const std::size_t comma = spec.find(',');
  if (bars != std::string::npos || comma == std::string::npos || comma == 0 ||
      comma + 1 == spec.size() || spec.find(',', comma + 1) != std::string::npos) {
    throw std::invalid_argument("camera spec '" + spec +
                                "': expected LEFT,RIGHT (device indices, files or URLs), "
                                "LEFT_PIPELINE || RIGHT_PIPELINE, or sbs:INPUT (one "
                                "side-by-side camera)");
  }
  settings.left = spec.substr(0, comma);
  settings.right = spec.substr(comma + 1);
  settings.side_by_side = false;
}

void CameraFrameSource::Open(Eye& eye, const CameraSourceSettings& settings) {
  eye.recorded = IsRecording(eye.input);
  const int timeout_ms = static_cast<int>(settings.read_timeout_s * 1000);
  const std::vector<int> params = {cv::CAP_PROP_OPEN_TIMEOUT_MSEC, std::max(timeout_ms, 1),
                                   cv::CAP_PROP_READ_TIMEOUT_MSEC, std::max(timeout_ms, 1)};
  bool opened = false;
  if (IsDeviceIndex(eye.input)) {
    opened = eye.capture.open(std::stoi(eye.input), cv::CAP_ANY, params);
  } else if (IsPipeline(eye.input)) {
    opened = eye.capture.open(eye.input, cv::CAP_GSTREAMER, params);
  } else if (eye.recorded && eye.input.find('%') == std::string::npos &&
             !std::filesystem::exists(eye.input)) {
    opened = false;  // spare the backends' own noise: the file is not there
  } else {
    opened = eye.capture.open(eye.input, cv::CAP_ANY, params);
  }
  if (!opened || !eye.capture.isOpened()) {
    throw std::runtime_error("camera '" + eye.input +
                             "' cannot be opened (no such device, file or stream, or no "
                             "VideoCapture backend for it)");
  }
  if (settings.rate_hz > 0 && !eye.recorded) eye.capture.set(cv::CAP_PROP_FPS, settings.rate_hz);
}

CameraFrameSource::CameraFrameSource(CameraSourceSettings settings)
    : settings_(std::move(settings)) {
  if (settings_.left.empty() || (!settings_.side_by_side && settings_.right.empty())) {
    throw std::invalid_argument(
        "camera source: two inputs (left and right) or one side-by-side input are needed");
  }
  if (settings_.max_consecutive_failures < 1) {
    throw std::invalid_argument("camera source: max_consecutive_failures: " +
                                std::to_string(settings_.max_consecutive_failures) +
                                " must be >= 1");
  }
  if (!settings_.now_ns) {
    settings_.now_ns = [] {
      return std::chrono::duration_cast<std::chrono::nanoseconds>(
                 std::chrono::steady_clock::now().time_since_epoch())
          .count();
    };
  }
  eyes_[0].input = settings_.left;
  Open(eyes_[0], settings_);
  if (!settings_.side_by_side) {
    eyes_[1].input = settings_.right;
    Open(eyes_[1], settings_);
  }
}

std::string CameraFrameSource::description() const {
  return settings_.side_by_side ? "side-by-side camera '" + settings_.left + "'"
                                : "cameras '" + settings_.left + "', '" + settings_.right + "'";
}

FrameStatus CameraFrameSource::Next(datasets::StereoFrame& frame) {
  const std::size_t read = reads_++;
  const int n_eyes = settings_.side_by_side ? 1 : 2;
  // Grab both first, decode after: keeps the two exposures as close as the backend allows.
  bool grabbed[2] = {false, false};
  for (int e = 0; e < n_eyes; ++e) grabbed[e] = eyes_[e].capture.grab();
  const std::int64_t t_capture_ns = settings_.now_ns();
  for (int e = 0; e < n_eyes; ++e) {
    if (grabbed[e]) grabbed[e] = eyes_[e].capture.retrieve(raw_[e]) && !raw_[e].empty();
    eyes_[e].failures = grabbed[e] ? 0 : eyes_[e].failures + 1;
  }
  const bool all_failed = n_eyes == 1 ? !grabbed[0] : (!grabbed[0] && !grabbed[1]);
  const bool any_failed = !grabbed[0] || (n_eyes == 2 && !grabbed[1]);
  if (any_failed) {
    std::string who;
    for (int e = 0; e < n_eyes; ++e) {
      if (!grabbed[e]) {
        who += (who.empty() ? "" : " and ") + std::string(e == 0 ? "cam0" : "cam1") + " '" +
               eyes_[e].input + "'";
      }
    }
    const int worst = std::max(eyes_[0].failures, n_eyes == 2 ? eyes_[1].failures : 0);
    const bool recordings_ended = all_failed && eyes_[0].recorded &&
                                  (n_eyes == 1 || eyes_[1].recorded) && eyes_[0].failures == 1 &&
                                  (n_eyes == 1 || eyes_[1].failures == 1);
    if (recordings_ended) return End();  // both recordings ended together: a normal end
    if (worst >= settings_.max_consecutive_failures) {
      return End(who + " stopped delivering: " + std::to_string(worst) +
                 " consecutive reads failed (after " + std::to_string(delivered()) +
                 " stereo frames)");
    }
    return Drop(who + " delivered no image at read " + std::to_string(read));
  }
  cv::Mat left_raw = raw_[0], right_raw;
  if (settings_.side_by_side) {
    if (raw_[0].cols % 2 != 0) {
      return Drop("side-by-side image of odd width " + std::to_string(raw_[0].cols));
    }
    const int half = raw_[0].cols / 2;
    left_raw = raw_[0](cv::Rect(0, 0, half, raw_[0].rows));
    right_raw = raw_[0](cv::Rect(half, 0, half, raw_[0].rows));
  } else {
    right_raw = raw_[1];
  }
  const calibration::StereoRig& rig = settings_.rig;
  if (auto why = ToGrey(left_raw, {rig.cam0.width_px, rig.cam0.height_px}, frame.left)) {
    return Drop("cam0 '" + eyes_[0].input + "' delivered " + *why);
  }
  if (auto why = ToGrey(right_raw, {rig.cam1.width_px, rig.cam1.height_px}, frame.right)) {
    return Drop(std::string("cam1 '") + eyes_[n_eyes - 1].input + "' delivered " + *why);
  }
  const bool recorded = eyes_[0].recorded && (n_eyes == 1 || eyes_[1].recorded);
  if (recorded) {
    const double rate = rig.rate_hz > 0 ? rig.rate_hz : (settings_.rate_hz > 0 ? settings_.rate_hz : 10.0);
    frame.t_ns = static_cast<std::int64_t>(std::llround(static_cast<double>(read) * 1e9 / rate));
  } else {
    // A clock that does not move forwards (coarse or stepped) still gives increasing stamps.
    frame.t_ns = std::max(t_capture_ns, last_t_ns_ + 1);
  }
  last_t_ns_ = frame.t_ns;
  frame.index = delivered();
  frame.left_path.clear();
  frame.right_path.clear();
  return Deliver();
}

// ---------------------------------------------------------------------------------------------

SimFrameSource::SimFrameSource(const calibration::StereoRig& rig, StereoRenderFunction render,
                               std::int64_t start_ns, std::size_t max_frames)
    : rig_(rig), render_(std::move(render)), start_ns_(start_ns), max_frames_(max_frames) {
  if (!(rig_.rate_hz > 0)) {
    throw std::invalid_argument("simulated camera: rate_hz: " + std::to_string(rig_.rate_hz) +
                                " must be > 0");
  }
  if (!render_) throw std::invalid_argument("simulated camera: no renderer");
}

std::optional<std::size_t> SimFrameSource::size() const {
  if (max_frames_ == 0) return std::nullopt;
  return max_frames_;
}

FrameStatus SimFrameSource::Next(datasets::StereoFrame& frame) {
  if (max_frames_ != 0 && next_ >= max_frames_) return End();
  const std::size_t index = next_++;
  const std::int64_t t_ns =
      start_ns_ + static_cast<std::int64_t>(std::llround(static_cast<double>(index) * 1e9 / rig_.rate_hz));
  if (!render_(t_ns, frame.left, frame.right)) return End();
  const cv::Size size0(rig_.cam0.width_px, rig_.cam0.height_px);
  const cv::Size size1(rig_.cam1.width_px, rig_.cam1.height_px);
  if (frame.left.type() != CV_8UC1 || frame.right.type() != CV_8UC1 ||
      frame.left.size() != size0 || frame.right.size() != size1) {
    return Drop("renderer delivered " + SizeText(frame.left.size()) + " / " +
                SizeText(frame.right.size()) + " images where the rig is " + SizeText(size0) +
                " / " + SizeText(size1) + " CV_8UC1");
  }
  frame.t_ns = t_ns;
  frame.index = index;
  frame.left_path.clear();
  frame.right_path.clear();
  return Deliver();
}

}  // namespace pointguard::perception
