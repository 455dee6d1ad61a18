#pragma once
// Everything a run writes into OUT (log.csv, inputs.csv, targets.csv, stereo.mp4) and the
// perception statistics of its summary. The control side (RecordTick, RecordInput) never
// allocates: in real time it runs on the control thread, the writers on their own threads.
#include <array>
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "pointguard/app/pipeline/annotate.h"
#include "pointguard/app/pipeline/closed_loop.h"
#include "pointguard/app/pipeline/perception_stage.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/record/video_writer.h"
#include "pointguard/control/kinematics.h"

namespace pointguard::app {

// Perception's truth for frame-level statistics: each target in W at the capture.
struct FrameTruth {
  std::array<std::optional<Eigen::Vector3d>, 2> p_W;
  std::array<bool, 2> hidden{};     // by the robot's own body
  std::array<bool, 2> countable{};  // fully visible: what the detection rate counts
  bool known_visibility = false;
};

struct RecorderSettings {
  std::string out;                       // the run's directory (created)
  std::vector<std::string> log_columns;  // ClosedLoop::LogColumns
  bool threaded = false;                 // the writers on their own threads (real time)
  bool video = false;
  VideoCodec video_codec = VideoCodec::kMpeg4;
  bool has_truth = false;
  bool truth_has_visibility = false;     // sim and datasets say which target was hidden
  std::int64_t start_ns = 0;             // the run's start, for the video's clock
};

class Recorder {
 public:
  // Throws std::runtime_error naming a file that cannot be written.
  Recorder(const control::RobotModel& model, const PerceptionStage& perception, RecorderSettings settings);

  LogWriter& log() { return *log_; }
  void set_start_ns(std::int64_t start_ns) { settings_.start_ns = start_ns; }

  // Control side (allocation-free; the control thread in real time).
  void RecordTick(const ClosedLoop& loop);
  void RecordInput(std::int64_t tick, std::int64_t now_ns, const TargetHandoff& handoff);

  // Perception side: targets.csv, statistics, video. `q` is the robot at capture.
  void RecordFrame(const PerceptionResult& result, const datasets::StereoFrame& frame, const FrameTruth& truth,
                   const Eigen::VectorXd& q, const std::array<bool, 2>& gaze_on);
  void CountDropped() { ++dropped_; }

  // Closes every file (idempotent); throws the first write error.
  void Close();

  // The summary's "perception" block.
  nlohmann::json PerceptionJson() const;
  std::int64_t frames() const { return frames_; }
  std::string video_codec() const { return video_ ? video_->codec() : ""; }
  std::int64_t video_frames() const { return video_ ? video_->frames() : 0; }

 private:
  // Per-target statistics over perception frames.
  struct TargetStats {
    std::int64_t frames = 0, countable = 0, detected_countable = 0, triangulated = 0, hidden = 0;
    double sq_error_sum = 0;
    double sq_depth_ratio_sum = 0;  // (error / depth in C0)^2, perception's accuracy measure
    std::int64_t error_samples = 0;
  };

  const control::RobotModel& model_;
  const PerceptionStage& perception_;
  RecorderSettings settings_;
  control::KinematicsWorkspace ws_;
  StereoFrameAnnotator annotator_;
  std::unique_ptr<LogWriter> log_;
  std::unique_ptr<LogWriter> inputs_;
  std::ofstream targets_csv_;
  std::unique_ptr<Mp4Writer> video_;
  std::vector<TargetStats> stats_;
  std::vector<double> processing_s_;
  std::int64_t frames_ = 0;
  std::int64_t dropped_ = 0;
};

}  // namespace pointguard::app
