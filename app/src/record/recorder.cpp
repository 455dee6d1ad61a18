#include "pointguard/app/record/recorder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "pointguard/app/record/handoff_csv.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/app/hands.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();


std::string Exact(double value) {
  char text[32];
  return std::string(text, FormatExactDouble(value, text));
}

}  // namespace

Recorder::Recorder(const control::RobotModel& model, const PerceptionStage& perception, RecorderSettings settings)
    : model_(model), perception_(perception), settings_(std::move(settings)), ws_(model), annotator_(model) {
  fs::create_directories(settings_.out);
  const std::string& out = settings_.out;
  // A previous run's summary, plots and video in OUT would describe the old log beside this
  // run's new one, which is truncated below: a run stopped before the end (a crash, a kill)
  // must not leave a folder that contradicts itself. Only files a run writes are removed.
  for (const char* stale : {"summary.json", "fig7.png", "targets.png", "hand_error.png", "stereo.mp4"}) {
    std::error_code ignored;  // absent is fine; a real failure shows when the file is written
    fs::remove(fs::path(out) / stale, ignored);
  }
  LogSchema log_schema(settings_.log_columns);
  if (settings_.threaded) {
    log_ = std::make_unique<ThreadedCsvLogWriter>(out + "/log.csv", std::move(log_schema));
    inputs_ = std::make_unique<ThreadedCsvLogWriter>(out + "/inputs.csv", LogSchema(HandoffColumns()), 1024);
  } else {
    log_ = std::make_unique<CsvLogWriter>(out + "/log.csv", std::move(log_schema));
    inputs_ = std::make_unique<CsvLogWriter>(out + "/inputs.csv", LogSchema(HandoffColumns()));
  }
  targets_csv_.open(out + "/targets.csv");
  if (!targets_csv_) throw std::runtime_error(out + "/targets.csv: cannot be written");
  targets_csv_ << "#timestamp [ns],id,p_BT_x [m],p_BT_y [m],p_BT_z [m]\n";
  stats_.resize(perception_.targets().targets.size());
  if (settings_.video) {
    const calibration::StereoRig& rig = perception_.rig();
    const double fps = rig.rate_hz > 0 ? rig.rate_hz : 10.0;
    video_ = std::make_unique<Mp4Writer>(out + "/stereo.mp4", fps,
                                         cv::Size(rig.cam0.width_px + rig.cam1.width_px, std::max(rig.cam0.height_px, rig.cam1.height_px)),
                                         settings_.video_codec);
  }
}

void Recorder::RecordTick(const ClosedLoop& loop) {
  if (LogRow* row = log_->BeginRow()) {
    loop.FillRow(*row, settings_.has_truth);
    log_->CommitRow();
  }
}

void Recorder::RecordInput(std::int64_t tick, std::int64_t now_ns, const TargetHandoff& h) {
  if (LogRow* row = inputs_->BeginRow()) {
    FillHandoffRow(tick, now_ns, h, *row);
    inputs_->CommitRow();
  }
}

void Recorder::RecordFrame(const PerceptionResult& result, const datasets::StereoFrame& frame, const FrameTruth& truth,
                           const Eigen::VectorXd& q, const std::array<bool, 2>& gaze_on) {
  ++frames_;
  processing_s_.push_back(result.processing_s);
  control::ForwardKinematics(model_, q, ws_);
  const Eigen::Isometry3d X_BW = ws_.X_BW();
  const Eigen::Isometry3d& X_WF = result.handoff.X_WF;
  const auto& described = perception_.targets().targets;
  for (std::size_t i = 0; i < result.targets.size() && i < stats_.size(); ++i) {
    const perception::TrackedTarget& t = result.targets[i];
    TargetStats& st = stats_[i];
    ++st.frames;
    const perception::TagSighting* sighting = result.detection.Find(t.id);
    const bool triangulated = sighting != nullptr && sighting->status == perception::SightingStatus::kTriangulated;
    if (triangulated) ++st.triangulated;
    const std::size_t hand = HandIndex(described[i].hand);
    if (truth.known_visibility) {
      if (truth.hidden[hand]) ++st.hidden;
      if (truth.countable[hand]) {
        ++st.countable;
        if (triangulated) ++st.detected_countable;
      }
    } else {
      ++st.countable;
      if (triangulated) ++st.detected_countable;
    }
    if (t.state == perception::TrackState::kLost) continue;
    const Eigen::Vector3d p_W = X_WF * t.p_BT;
    const Eigen::Vector3d p_B = X_BW * p_W;
    targets_csv_ << result.capture_ns << ',' << t.id << ',' << Exact(p_B.x()) << ',' << Exact(p_B.y()) << ','
                 << Exact(p_B.z()) << '\n';
    if (truth.p_W[hand]) {
      const double e = (p_W - *truth.p_W[hand]).norm();
      const double depth = (result.X_WC0.inverse() * *truth.p_W[hand]).z();
      st.sq_error_sum += e * e;
      st.sq_depth_ratio_sum += std::pow(e / std::max(1e-3, depth), 2);
      ++st.error_samples;
    }
  }
  if (video_) {
    AnnotationInput in;
    in.frame = &frame;
    in.result = &result;
    in.rig = &perception_.rig();
    in.robot = &ws_;
    in.gaze_on = gaze_on;
    in.hidden = truth.hidden;
    std::ostringstream status;
    status << std::fixed << std::setprecision(1) << "t " << 1e-9 * static_cast<double>(result.capture_ns - settings_.start_ns)
           << " s  frame " << result.index;
    for (const perception::TrackedTarget& t : result.targets) {
      status << "  tag " << t.id << ": " << perception::TrackStateName(t.state);
    }
    in.status = status.str();
    video_->Write(annotator_.Annotate(in));
  }
}


void Recorder::Close() {
  log_->Close();
  inputs_->Close();
  if (targets_csv_.is_open()) {
    targets_csv_.close();
    if (!targets_csv_) throw std::runtime_error(settings_.out + "/targets.csv: write failed");
  }
  if (video_) video_->Close();
}

nlohmann::json Recorder::PerceptionJson() const {
  nlohmann::json j;
  j["frames"] = frames_;
  j["dropped_frames"] = dropped_;
  nlohmann::json per_target = nlohmann::json::array();
  double min_visible = 1.0;
  bool any_visibility = false;
  const auto& described = perception_.targets().targets;
  nlohmann::json rate = nlohmann::json::object(), rmse = nlohmann::json::object(), visible = nlohmann::json::object(),
                 rmse_ratio = nlohmann::json::object();
  for (std::size_t i = 0; i < stats_.size(); ++i) {
    const TargetStats& st = stats_[i];
    const std::string hand(datasets::HandName(described[i].hand));
    const double detection_rate = st.countable > 0 ? static_cast<double>(st.detected_countable) / static_cast<double>(st.countable) : kNan;
    rate[hand] = FiniteOrNull(detection_rate);
    rmse[hand] = st.error_samples > 0 ? nlohmann::json(std::sqrt(st.sq_error_sum / static_cast<double>(st.error_samples))) : nlohmann::json(nullptr);
    rmse_ratio[hand] = st.error_samples > 0 ? nlohmann::json(std::sqrt(st.sq_depth_ratio_sum / static_cast<double>(st.error_samples)))
                                            : nlohmann::json(nullptr);
    if (settings_.has_truth && st.frames > 0 && settings_.truth_has_visibility) {
      const double fraction = 1.0 - static_cast<double>(st.hidden) / static_cast<double>(st.frames);
      visible[hand] = fraction;
      min_visible = std::min(min_visible, fraction);
      any_visibility = true;
    }
    per_target.push_back({{"id", described[i].id}, {"hand", hand}, {"frames", st.frames},
                          {"fully_visible_frames", st.countable}, {"triangulated_frames", st.triangulated},
                          {"hidden_by_robot_frames", st.hidden}});
  }
  j["detection_rate"] = rate;
  j["tracking_rmse_m"] = rmse;
  j["tracking_rmse_depth_ratio"] = rmse_ratio;
  j["visible_fraction"] = visible;
  j["target_visible_fraction"] = any_visibility ? nlohmann::json(min_visible) : nlohmann::json(nullptr);
  j["targets"] = per_target;
  std::vector<double> ms;
  for (double s : processing_s_) ms.push_back(1e3 * s);
  std::sort(ms.begin(), ms.end());
  j["processing_ms"] = {{"median", ms.empty() ? 0.0 : ms[ms.size() / 2]},
                        {"p99", ms.empty() ? 0.0 : ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(ms.size())))]}};
  return j;
}

}  // namespace pointguard::app
