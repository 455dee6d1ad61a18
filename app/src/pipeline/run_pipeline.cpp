#include "pointguard/app/pipeline/run_pipeline.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "pointguard/app/dds/controller_samples.h"
#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/state_publisher.h"
#include "pointguard/app/pipeline/annotate.h"
#include "pointguard/app/pipeline/closed_loop.h"
#include "pointguard/app/pipeline/perception_stage.h"
#include "pointguard/app/pipeline/pointing.h"
#include "pointguard/app/pipeline/sim_world.h"
#include "pointguard/app/plot/run_plots.h"
#include "pointguard/app/progress_bar.h"
#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/record/replay.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/app/record/video_writer.h"
#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/runtime/lockstep_scheduler.h"
#include "pointguard/app/runtime/periodic_loop.h"
#include "pointguard/app/runtime/realtime.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "pointguard/app/scenario_report.h"
#include "pointguard/app/spsc_queue.h"
#include "pointguard/calibration/sensor_yaml.h"
#include "pointguard/perception/frame_source.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/target_motion.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;
using control::kNumHands;

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
// Sim runs start where `generate` datasets do, so both kinds of run share a time base.
constexpr std::int64_t kSimStartNs = 1'600'000'000'000'000'000;

nlohmann::json Finite(double value) { return std::isfinite(value) ? nlohmann::json(value) : nlohmann::json(nullptr); }

std::string Exact(double value) {
  char text[32];
  return std::string(text, FormatExactDouble(value, text));
}

// The robot's posture at the start: rest, head tilted down to the workspace (as `generate`).
Eigen::VectorXd InitialPosture(const control::RobotModel& model) {
  return robot_sim::RestWith(model, robot_sim::kGeneratePosture);
}

// A copy of the robot's joint values, fixed size, for the hand-off to the capture thread.
struct RobotSnapshot {
  static constexpr std::size_t kCapacity = 64;
  std::int64_t t_ns = 0;
  std::array<double, kCapacity> q{};
  std::array<bool, kNumHands> gaze_on{};
  void Set(std::int64_t t, const Eigen::VectorXd& values, const control::StepResult& r) {
    t_ns = t;
    for (Eigen::Index j = 0; j < values.size() && j < static_cast<Eigen::Index>(kCapacity); ++j) q[static_cast<std::size_t>(j)] = values[j];
    gaze_on = r.gaze_capsule_on;
  }
  Eigen::VectorXd Get(int n) const {
    Eigen::VectorXd out(n);
    for (int j = 0; j < n; ++j) out[j] = q[static_cast<std::size_t>(j)];
    return out;
  }
};

// One captured frame on its way to perception.
struct CaptureItem {
  datasets::StereoFrame frame;
  RobotSnapshot robot;
  std::optional<SimCapture> sim;
};

// Owns the model on the heap: the controller, the simulator and the world refer to it while
// the set-up moves.
struct RunSetup {
  RunSetup(RunOptions o, std::unique_ptr<control::RobotModel> m)
      : options(std::move(o)), model_owner(std::move(m)), model(*model_owner) {}
  RunOptions options;
  RunConfig config;
  std::string config_text;  // the --config file, verbatim (replay repeats it)
  std::unique_ptr<control::RobotModel> model_owner;
  const control::RobotModel& model;
  Eigen::VectorXd q0;
  std::unique_ptr<SimWorld> world;                       // sim
  std::unique_ptr<perception::StereoFrameSource> source; // dataset, camera
  const datasets::EurocReader* reader = nullptr;         // dataset
  std::unique_ptr<PerceptionStage> perception;
  Eigen::Isometry3d X_WB0 = Eigen::Isometry3d::Identity();  // the base at the start
  std::int64_t start_ns = 0;
  std::int64_t duration_ns = 0;  // 0: until the source ends or a stop
  bool realtime = false;
  bool has_truth = false;
};

// Datasets and cameras see from a rig fixed in B (T_BS): the midpoint of its two cameras,
// where the gaze capsules start. The sim's cameras are in the head: nullopt.
std::optional<Eigen::Vector3d> FixedCameraInB(const RunSetup& s) {
  if (s.world) return std::nullopt;
  return s.perception->rig().CentreInB();
}

control::RobotModel LoadModel(const std::string& path) {
  return robot_sim::LoadRobotModel(path.empty() ? robot_sim::DefaultRobotModelPath() : fs::path(path));
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read the config file");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Perception's truth for frame-level statistics: each target in W at the capture.
struct FrameTruth {
  std::array<std::optional<Eigen::Vector3d>, 2> p_W;
  std::array<bool, 2> hidden{};     // by the robot's own body
  std::array<bool, 2> countable{};  // fully visible: what the detection rate counts
  bool known_visibility = false;
};

// Per-target statistics over perception frames.
struct TargetStats {
  std::int64_t frames = 0, countable = 0, detected_countable = 0, triangulated = 0, hidden = 0;
  double sq_error_sum = 0;
  double sq_depth_ratio_sum = 0;  // (error / depth in C0)^2, perception's accuracy measure
  std::int64_t error_samples = 0;
};

// Everything a run writes, and the statistics of the perception side.
class Recorder {
 public:
  Recorder(const RunSetup& s, const ClosedLoop& loop, bool threaded)
      : setup_(s), model_(s.model), ws_(s.model), annotator_(s.model) {
    fs::create_directories(s.options.out);
    const std::string out = s.options.out;
    // A previous run's summary, plots and video in OUT would describe the old log beside this
    // run's new one, which is truncated below: a run stopped before the end (a crash, a kill)
    // must not leave a folder that contradicts itself. Only files a run writes are removed.
    for (const char* stale : {"summary.json", "fig7.png", "targets.png", "hand_error.png", "stereo.mp4"}) {
      std::error_code ignored;  // absent is fine; a real failure shows when the file is written
      fs::remove(fs::path(out) / stale, ignored);
    }
    LogSchema log_schema(loop.LogColumns(s.has_truth));
    std::vector<std::string> input_columns = {"tick", "now_ns", "capture_ns", "frame"};
    for (int k = 0; k < 12; ++k) input_columns.push_back("X_WF_" + std::to_string(k));
    for (const char* hand : {"right", "left"}) {
      for (const char* c : {"has", "id", "initialized", "t_ns", "x0", "x1", "x2", "x3", "x4", "x5"}) {
        input_columns.push_back(std::string(hand) + "_" + c);
      }
    }
    if (threaded) {
      log_ = std::make_unique<ThreadedCsvLogWriter>(out + "/log.csv", std::move(log_schema));
      inputs_ = std::make_unique<ThreadedCsvLogWriter>(out + "/inputs.csv", LogSchema(input_columns), 1024);
    } else {
      log_ = std::make_unique<CsvLogWriter>(out + "/log.csv", std::move(log_schema));
      inputs_ = std::make_unique<CsvLogWriter>(out + "/inputs.csv", LogSchema(input_columns));
    }
    targets_csv_.open(out + "/targets.csv");
    if (!targets_csv_) throw std::runtime_error(out + "/targets.csv: cannot be written");
    targets_csv_ << "#timestamp [ns],id,p_BT_x [m],p_BT_y [m],p_BT_z [m]\n";
    stats_.resize(s.perception->targets().targets.size());
    if (s.options.video) {
      const calibration::StereoRig& rig = s.perception->rig();
      const double fps = rig.rate_hz > 0 ? rig.rate_hz : 10.0;
      video_ = std::make_unique<Mp4Writer>(out + "/stereo.mp4", fps,
                                           cv::Size(rig.cam0.width_px + rig.cam1.width_px, std::max(rig.cam0.height_px, rig.cam1.height_px)),
                                           s.options.video_codec);
    }
  }

  LogWriter& log() { return *log_; }

  // Control side (allocation-free; the control thread in real time).
  void RecordTick(const ClosedLoop& loop) {
    if (LogRow* row = log_->BeginRow()) {
      loop.FillRow(*row, setup_.has_truth);
      log_->CommitRow();
    }
  }
  void RecordInput(std::int64_t tick, std::int64_t now_ns, const TargetHandoff& h) {
    LogRow* row = inputs_->BeginRow();
    if (row == nullptr) return;
    std::size_t c = 0;
    row->Set(c++, tick);
    row->Set(c++, now_ns);
    row->Set(c++, h.capture_ns);
    row->Set(c++, h.frame_index);
    for (int r = 0; r < 3; ++r) {
      for (int k = 0; k < 3; ++k) row->Set(c++, h.X_WF.linear()(r, k));
    }
    for (int k = 0; k < 3; ++k) row->Set(c++, h.X_WF.translation()[k]);
    for (std::size_t hand = 0; hand < kNumHands; ++hand) {
      const perception::TargetTrack& t = h.tracks[hand];
      row->Set(c++, h.has_track[hand] ? 1 : 0);
      row->Set(c++, t.id);
      row->Set(c++, t.initialized ? 1 : 0);
      row->Set(c++, t.t_ns);
      for (int k = 0; k < 6; ++k) row->Set(c++, t.x[k]);
    }
    inputs_->CommitRow();
  }

  // Perception side: targets.csv, statistics, video. `q` is the robot at capture.
  void RecordFrame(const PerceptionResult& result, const datasets::StereoFrame& frame, const FrameTruth& truth,
                   const Eigen::VectorXd& q, const std::array<bool, 2>& gaze_on) {
    ++frames_;
    processing_s_.push_back(result.processing_s);
    control::ForwardKinematics(model_, q, ws_);
    const Eigen::Isometry3d X_BW = ws_.X_BW();
    const Eigen::Isometry3d& X_WF = result.handoff.X_WF;
    const auto& described = setup_.perception->targets().targets;
    for (std::size_t i = 0; i < result.targets.size() && i < stats_.size(); ++i) {
      const perception::TrackedTarget& t = result.targets[i];
      TargetStats& st = stats_[i];
      ++st.frames;
      const perception::TagSighting* sighting = result.detection.Find(t.id);
      const bool triangulated = sighting != nullptr && sighting->status == perception::SightingStatus::kTriangulated;
      if (triangulated) ++st.triangulated;
      const std::size_t hand = described[i].hand == datasets::Hand::kLeft ? 1 : 0;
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
      in.rig = &setup_.perception->rig();
      in.robot = &ws_;
      in.gaze_on = gaze_on;
      in.hidden = truth.hidden;
      std::ostringstream status;
      status << std::fixed << std::setprecision(1) << "t " << 1e-9 * static_cast<double>(result.capture_ns - setup_.start_ns)
             << " s  frame " << result.index;
      for (const perception::TrackedTarget& t : result.targets) {
        status << "  tag " << t.id << ": " << perception::TrackStateName(t.state);
      }
      in.status = status.str();
      video_->Write(annotator_.Annotate(in));
    }
  }

  void CountDropped() { ++dropped_; }

  // Closes every file (idempotent); throws the first write error.
  void Close() {
    log_->Close();
    inputs_->Close();
    if (targets_csv_.is_open()) {
      targets_csv_.close();
      if (!targets_csv_) throw std::runtime_error(setup_.options.out + "/targets.csv: write failed");
    }
    if (video_) video_->Close();
  }

  nlohmann::json PerceptionJson() const {
    nlohmann::json j;
    j["frames"] = frames_;
    j["dropped_frames"] = dropped_;
    nlohmann::json per_target = nlohmann::json::array();
    double min_visible = 1.0;
    bool any_visibility = false;
    const auto& described = setup_.perception->targets().targets;
    nlohmann::json rate = nlohmann::json::object(), rmse = nlohmann::json::object(), visible = nlohmann::json::object(),
                   rmse_ratio = nlohmann::json::object();
    for (std::size_t i = 0; i < stats_.size(); ++i) {
      const TargetStats& st = stats_[i];
      const std::string hand(datasets::HandName(described[i].hand));
      const double detection_rate = st.countable > 0 ? static_cast<double>(st.detected_countable) / static_cast<double>(st.countable) : kNan;
      rate[hand] = Finite(detection_rate);
      rmse[hand] = st.error_samples > 0 ? nlohmann::json(std::sqrt(st.sq_error_sum / static_cast<double>(st.error_samples))) : nlohmann::json(nullptr);
      rmse_ratio[hand] = st.error_samples > 0 ? nlohmann::json(std::sqrt(st.sq_depth_ratio_sum / static_cast<double>(st.error_samples)))
                                              : nlohmann::json(nullptr);
      if (setup_.has_truth && st.frames > 0 && (setup_.world || setup_.reader)) {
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

  std::int64_t frames() const { return frames_; }
  std::string video_codec() const { return video_ ? video_->codec() : ""; }
  std::int64_t video_frames() const { return video_ ? video_->frames() : 0; }

 private:
  const RunSetup& setup_;
  const control::RobotModel& model_;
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

// DDS: the participant and the publisher, or nothing with --no-dds.
struct DdsBridge {
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::StatePublisher> publisher;
  std::string description;
  dds::JointStateSample joint_state;
  dds::CollisionStatusSample collision;
  dds::TargetsSample targets;

  DdsBridge(const RunSetup& s, const control::Controller& controller) {
    if (s.options.no_dds || !s.config.dds.enabled) return;
    const dds::DomainConfig config = dds::ResolveDomainConfig(s.config.dds.config);
    description = dds::Describe(config);
    participant = std::make_unique<dds::Participant>(s.config.dds.domain_id, config);
    dds::StatePublisherConfig pc;
    pc.joint_names = dds::JointNames(s.model);
    pc.segment_names = dds::SegmentNames(controller.world());
    publisher = std::make_unique<dds::StatePublisher>(*participant, pc);
  }
  // The control thread, every tick: never blocks.
  void PushState(const ClosedLoop& loop) {
    if (!publisher) return;
    const std::int64_t stamp = dds::WallClockNs();
    dds::FillJointState(loop.sim().q(), loop.sim().qdot(), stamp, &joint_state);
    publisher->PushJointState(joint_state);
    dds::FillCollisionStatus(loop.controller().result(), loop.controller().kinematics().X_BW(), stamp, &collision);
    publisher->PushCollisionStatus(collision);
  }
  // The perception thread, every frame.
  void PushTargets(const PerceptionResult& result, const Eigen::Isometry3d& X_BW) {
    if (!publisher) return;
    targets.stamp_ns = dds::WallClockNs();
    targets.count = 0;
    for (const perception::TrackedTarget& t : result.targets) {
      if (targets.count >= dds::TargetsSample::kCapacity) break;
      dds::TargetSample& out = targets.targets[targets.count++];
      out.id = static_cast<std::uint32_t>(t.id);
      out.hand = t.hand == datasets::Hand::kLeft ? dds::Hand::kLeft : dds::Hand::kRight;
      const Eigen::Isometry3d X_BF = X_BW * result.handoff.X_WF;
      out.p_BT = X_BF * t.p_BT;
      out.v_BT = X_BF.linear() * t.v_BT;
      out.visible = t.visible;
      out.stale_age = std::isfinite(t.age_s) ? t.age_s : 1e9;
      out.stamp_ns = targets.stamp_ns - static_cast<std::int64_t>(1e9 * std::min(out.stale_age, 1e9));
    }
    publisher->PushTargets(targets);
  }
  nlohmann::json Json() const {
    if (!publisher) return {{"enabled", false}};
    const dds::StatePublisherStats st = publisher->stats();
    return {{"enabled", true}, {"network", description}, {"joint_states_written", st.joint_states_written},
            {"collision_written", st.collision_written}, {"targets_written", st.targets_written},
            {"dropped", st.dropped}, {"write_errors", st.write_errors}};
  }
  void Close() {
    if (publisher) publisher->Flush(200 * kNsPerMillisecond);
    publisher.reset();
    participant.reset();
  }
};

FrameTruth SimTruth(const SimCapture& capture) {
  FrameTruth truth;
  truth.known_visibility = true;
  for (std::size_t i = 0; i < 2; ++i) {
    truth.p_W[i] = capture.X_WT[i].translation();
    truth.hidden[i] = capture.hidden[i];
    truth.countable[i] = capture.visible[i];
  }
  return truth;
}

FrameTruth DatasetTruth(const RunSetup& s, std::int64_t t_ns) {
  FrameTruth truth;
  if (s.reader == nullptr) return truth;
  const datasets::TargetsDescription& targets = s.perception->targets();
  for (const datasets::TargetPoint& p : s.reader->TruthAt(t_ns)) {
    const datasets::TargetSpec* spec = targets.Find(p.id);
    if (spec == nullptr) continue;
    const std::size_t hand = spec->hand == datasets::Hand::kLeft ? 1 : 0;
    if (!truth.p_W[hand]) truth.p_W[hand] = s.X_WB0 * p.p_BT;
  }
  const auto corners = s.reader->CornersAt(t_ns);
  if (!corners.empty()) {
    truth.known_visibility = true;
    truth.countable = {true, true};
    for (const datasets::CornerTruth& c : corners) {
      const datasets::TargetSpec* spec = targets.Find(c.id);
      if (spec == nullptr) continue;
      const std::size_t hand = spec->hand == datasets::Hand::kLeft ? 1 : 0;
      if (c.visibility == datasets::Visibility::kOccluded) truth.hidden[hand] = true;
      if (c.visibility != datasets::Visibility::kVisible) truth.countable[hand] = false;
    }
  }
  return truth;
}

// The true targets in W at a control tick: the sim's motion, or the dataset's latest truth.
class TickTruth {
 public:
  explicit TickTruth(const RunSetup& s) : s_(s) {}
  std::array<std::optional<Eigen::Vector3d>, 2> At(std::int64_t t_ns) {
    std::array<std::optional<Eigen::Vector3d>, 2> out;
    if (s_.world) {
      const auto X_WT = s_.world->TargetPoses(1e-9 * static_cast<double>(t_ns - s_.start_ns));
      for (std::size_t i = 0; i < 2; ++i) out[i] = X_WT[i].translation();
      return out;
    }
    if (s_.reader == nullptr) return out;
    const auto& times = s_.reader->timestamps_ns();
    while (next_ < times.size() && times[next_] <= t_ns) {
      const FrameTruth truth = DatasetTruth(s_, times[next_]);
      for (std::size_t i = 0; i < 2; ++i) {
        if (truth.p_W[i]) last_[i] = truth.p_W[i];
      }
      ++next_;
    }
    return last_;
  }

 private:
  const RunSetup& s_;
  std::size_t next_ = 0;
  std::array<std::optional<Eigen::Vector3d>, 2> last_;
};

RunSetup Setup(const RunOptions& o) {
  RunSetup s(o, std::make_unique<control::RobotModel>(LoadModel(o.model)));
  s.config.controller = control::ControllerConfig::FromModel(s.model);
  if (!o.config_file.empty()) {
    if (!fs::exists(o.config_file)) throw std::runtime_error(o.config_file + ": the config file does not exist");
    s.config_text = ReadText(o.config_file);
    ApplyRunConfigText(s.config_text, o.config_file, s.config);
  }
  if (o.duration_s) {
    if (!(*o.duration_s > 0)) throw std::runtime_error("--duration: " + std::to_string(*o.duration_s) + " s is not positive");
    s.config.sim.duration_s = *o.duration_s;
  }
  if (o.occlusion_avoidance) s.config.sim.occlusion_avoidance = *o.occlusion_avoidance;
  if (o.walk) s.config.sim.walk = *o.walk;
  s.q0 = InitialPosture(s.model);
  {
    control::KinematicsWorkspace ws(s.model);
    control::ForwardKinematics(s.model, s.q0, ws);
    s.X_WB0 = ws.X_WB();
  }
  s.realtime = o.realtime || o.source == SourceKind::kCamera;
  const perception::TargetPerceptionSettings& ps = s.config.perception;
  switch (o.source) {
    case SourceKind::kSim: {
      s.world = std::make_unique<SimWorld>(s.model, s.config.sim, s.config.perception_rate_hz, o.input, s.q0);
      s.perception = PerceptionStage::Head(s.world->rig(), s.world->targets(), ps);
      s.start_ns = kSimStartNs;
      s.duration_ns = static_cast<std::int64_t>(std::llround(s.config.sim.duration_s * 1e9));
      s.has_truth = true;
      break;
    }
    case SourceKind::kDataset: {
      if (!fs::is_directory(o.input)) throw std::runtime_error("--dataset: '" + o.input + "' is not a directory");
      auto source = std::make_unique<perception::DatasetFrameSource>(o.input);
      s.reader = &source->reader();
      if (!s.reader->targets()) {
        throw std::runtime_error("--dataset: '" + o.input + "' has no mav0/targets0/sensor.yaml: nothing to point at");
      }
      if (s.reader->size() == 0) throw std::runtime_error("--dataset: '" + o.input + "' has no frames");
      s.perception = PerceptionStage::Fixed(s.reader->rig(), *s.reader->targets(), ps, s.X_WB0);
      s.start_ns = s.reader->timestamps_ns().front();
      const std::int64_t span = s.reader->timestamps_ns().back() - s.start_ns;
      const double rate = s.reader->rig().rate_hz > 0 ? s.reader->rig().rate_hz : 10.0;
      s.duration_ns = span + static_cast<std::int64_t>(std::llround(1e9 / rate));
      if (o.duration_s) s.duration_ns = std::min(s.duration_ns, static_cast<std::int64_t>(std::llround(*o.duration_s * 1e9)));
      s.reader->CheckFrameGaps(std::max<std::int64_t>(10'000'000'000, std::llround(100e9 / rate)), s.start_ns + s.duration_ns,
                               "the run would step its control loop through the whole gap; split the dataset, or end "
                               "the run before the gap with --duration");
      s.has_truth = !s.reader->ground_truth().empty();
      s.source = std::move(source);
      break;
    }
    case SourceKind::kCamera: {
      if (o.calibration.empty()) throw std::runtime_error("--camera needs --calibration DIR (cam0/sensor.yaml and cam1/sensor.yaml)");
      perception::CameraSourceSettings cs;
      perception::ParseCameraSpec(o.input, cs);
      FixedRig fixed = ReadFixedRig(o.calibration, o.targets);
      cs.rig = fixed.rig;
      s.perception = PerceptionStage::Fixed(cs.rig, fixed.targets, ps, s.X_WB0);
      s.source = std::make_unique<perception::CameraFrameSource>(cs);
      s.duration_ns = o.duration_s ? static_cast<std::int64_t>(std::llround(*o.duration_s * 1e9)) : 0;
      break;
    }
  }
  // The gaze capsules sized from the cards and the rig; the file's controller fields win.
  ApplyPointingDefaults(s.perception->targets(), s.perception->rig(), s.world != nullptr, s.config.controller);
  if (!s.config_text.empty()) {
    RunConfig from_file = s.config;
    ApplyRunConfigText(s.config_text, o.config_file, from_file);
    s.config.controller = from_file.controller;
  }
  return s;
}

std::optional<robot_sim::WalkCommand> Walk(const RunSetup& s) {
  if (!s.world || !s.config.sim.walk) return std::nullopt;
  robot_sim::WalkCommand walk;
  walk.distance = 0.4;  // m: a few steps towards the targets, which stay ahead in W
  return walk;
}

// ---------------------------------------------------------------------------------------
// Lockstep: one thread, the scheduler's timeline.

struct LockstepResult {
  double wall_s = 0;
  std::int64_t stopped_by_signal = 0;
};

LockstepResult RunLockstep(RunSetup& s, ClosedLoop& loop, Recorder& rec, DdsBridge& bridge) {
  SimulatedClock clock(s.start_ns);
  LockstepOptions lo;
  lo.control_period_ns = static_cast<std::int64_t>(std::llround(s.config.controller.dt * 1e9));
  lo.perception_period_ns = static_cast<std::int64_t>(std::llround(1e9 / s.config.perception_rate_hz));
  lo.perception_latency_ns = static_cast<std::int64_t>(std::llround(s.config.perception_latency_s * 1e9));
  lo.start_ns = s.start_ns;
  lo.duration_ns = s.duration_ns;
  if (s.reader) lo.capture_times_ns = s.reader->timestamps_ns();
  LockstepScheduler schedule(clock, lo);
  std::deque<TargetHandoff> pending;
  TickTruth tick_truth(s);
  datasets::StereoFrame frame;
  ProgressBar progress(std::string("run ") + SourceKindName(s.options.source),
                       static_cast<std::size_t>(s.duration_ns / lo.control_period_ns));
  const auto wall_start = std::chrono::steady_clock::now();
  LockstepResult result;
  for (LockstepEvent e; schedule.Next(&e);) {
    if (StopRequested()) break;
    if (s.options.max_ticks && loop.metrics().ticks >= *s.options.max_ticks) break;
    switch (e.kind) {
      case LockstepEvent::Kind::kCapture: {
        FrameTruth truth;
        Eigen::Isometry3d X_WC0 = Eigen::Isometry3d::Identity();
        if (s.world) {
          frame.t_ns = e.t_ns;
          frame.index = static_cast<std::size_t>(e.index);
          const SimCapture capture = s.world->Render(1e-9 * static_cast<double>(e.t_ns - s.start_ns), loop.sim().q(),
                                                     (s.config.sim.seed << 32) + static_cast<std::uint64_t>(e.index), frame);
          X_WC0 = capture.X_WC0;
          truth = SimTruth(capture);
        } else {
          const perception::FrameStatus status = s.source->Next(frame);
          if (status == perception::FrameStatus::kEnd) break;
          if (status == perception::FrameStatus::kDropped) {
            // A warning, not the console's report: the run goes on without the frame.
            std::cerr << "pointguard run: warning: frame dropped: " << s.source->last_error() << "\n";
            rec.CountDropped();
            break;
          }
          truth = DatasetTruth(s, frame.t_ns);
        }
        const PerceptionResult& r = s.perception->Process(frame, X_WC0);
        TargetHandoff handoff = r.handoff;
        handoff.frame_index = e.index;
        pending.push_back(handoff);
        rec.RecordFrame(r, frame, truth, loop.sim().q(), loop.controller().result().gaze_capsule_on);
        bridge.PushTargets(r, loop.controller().kinematics().X_BW());
        break;
      }
      case LockstepEvent::Kind::kPerceptionResult: {
        while (!pending.empty() && pending.front().frame_index < e.index) pending.pop_front();
        if (pending.empty() || pending.front().frame_index != e.index) break;  // a dropped frame
        rec.RecordInput(loop.metrics().ticks, e.t_ns, pending.front());
        loop.Deliver(pending.front(), e.t_ns);
        pending.pop_front();
        break;
      }
      case LockstepEvent::Kind::kControlTick: {
        if (s.has_truth) loop.SetTruth(tick_truth.At(e.t_ns));
        loop.Tick(e.index, e.t_ns, s.start_ns);
        rec.RecordTick(loop);
        bridge.PushState(loop);
        progress.Update(static_cast<std::size_t>(e.index + 1));
        break;
      }
    }
  }
  progress.Finish();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  return result;
}

// ---------------------------------------------------------------------------------------
// Real time: capture, perception and control threads; DDS and the log writers have their own.

struct RealtimeResult {
  double wall_s = 0;
  LoopStats loop;
  RealtimeReport realtime;
  std::int64_t frames_dropped_queue = 0;   // captures perception could not keep up with
  std::int64_t handoffs_dropped = 0;
  std::int64_t max_handoff_gap_ticks = 0;  // longest run of ticks without a fresh hand-off
};

RealtimeResult RunRealtime(RunSetup& s, ClosedLoop& loop, Recorder& rec, DdsBridge& bridge, std::ostream& console) {
  SteadyClock clock;
  SpscQueue<RobotSnapshot> robot_queue(256);
  SpscQueue<CaptureItem> frame_queue(2);
  SpscQueue<TargetHandoff> handoff_queue(16);
  std::atomic<bool> source_done{false};
  std::atomic<bool> control_done{false};
  std::atomic<std::int64_t> frames_dropped{0};
  std::atomic<std::int64_t> handoffs_dropped{0};
  const int n = s.model.num_joints();
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(s.config.controller.dt * 1e9));
  // Real-time runs keep their own timeline: t_ns of the log is the steady clock, from 0.
  const std::int64_t t0 = clock.NowNs() + 20 * kNsPerMillisecond;
  s.start_ns = t0;

  // Capture: renders (sim) at the camera rate from the latest robot state, or reads frames.
  std::thread capture([&] {
    RobotSnapshot latest;
    latest.Set(t0, s.q0, loop.controller().result());
    const auto drain = [&] {
      RobotSnapshot snap;
      while (robot_queue.TryPop(&snap)) latest = snap;
    };
    const std::int64_t frame_period = static_cast<std::int64_t>(std::llround(1e9 / s.config.perception_rate_hz));
    std::int64_t deadline = t0;
    std::optional<std::int64_t> first_frame_ns;
    for (std::int64_t index = 0; !control_done.load() && !StopRequested(); ++index) {
      CaptureItem item;
      if (s.world) {
        clock.SleepUntilNs(deadline);
        drain();
        item.frame.t_ns = clock.NowNs();
        item.frame.index = static_cast<std::size_t>(index);
        const double t_s = 1e-9 * static_cast<double>(item.frame.t_ns - t0);
        item.sim = s.world->Render(t_s, latest.Get(n), (s.config.sim.seed << 32) + static_cast<std::uint64_t>(index), item.frame);
        deadline = std::max(deadline + frame_period, clock.NowNs());
      } else {
        const perception::FrameStatus status = s.source->Next(item.frame);
        if (status == perception::FrameStatus::kEnd) break;
        if (status == perception::FrameStatus::kDropped) continue;
        // Recorded inputs (datasets, files) play at their own rate: a frame is due at its
        // timestamp. A live frame is already due: the sleep returns at once.
        if (!first_frame_ns) first_frame_ns = item.frame.t_ns;
        clock.SleepUntilNs(t0 + (item.frame.t_ns - *first_frame_ns));
        item.frame.t_ns = clock.NowNs();
        drain();
      }
      item.robot = latest;
      if (!frame_queue.TryPush(item)) frames_dropped.fetch_add(1);
    }
    source_done.store(true);
  });

  // Perception: detection, tracking, the hand-off, targets.csv, the video, DDS targets.
  std::thread perceive([&] {
    CaptureItem item;
    control::KinematicsWorkspace ws(s.model);
    for (;;) {
      if (!frame_queue.TryPop(&item)) {
        if ((source_done.load() && frame_queue.Size() == 0) || control_done.load()) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
        continue;
      }
      const Eigen::VectorXd q = item.robot.Get(n);
      control::ForwardKinematics(s.model, q, ws);
      const Eigen::Isometry3d X_WC0 = item.sim ? item.sim->X_WC0 : Eigen::Isometry3d::Identity();
      const PerceptionResult& r = s.perception->Process(item.frame, X_WC0);
      if (!handoff_queue.TryPush(r.handoff)) handoffs_dropped.fetch_add(1);
      const FrameTruth truth = item.sim ? SimTruth(*item.sim) : FrameTruth{};
      rec.RecordFrame(r, item.frame, truth, q, item.robot.gaze_on);
      bridge.PushTargets(r, ws.X_BW());
    }
  });

  // Control: 200 Hz on absolute deadlines. No allocation, locks or I/O from here on.
  RealtimeResult result;
  std::thread control([&] {
    result.realtime = ApplyRealtime(RealtimeOptions{});
    PeriodicLoop periodic(clock, LoopOptions{.period_ns = period_ns, .max_ticks = -1, .first_deadline_ns = t0});
    TickTruth tick_truth(s);
    std::int64_t since_handoff = 0;
    RobotSnapshot snap;
    result.loop = periodic.Run([&](const TickInfo& tick) {
      TargetHandoff h;
      bool fresh = false;
      while (handoff_queue.TryPop(&h)) {
        rec.RecordInput(tick.tick, tick.deadline_ns, h);
        loop.Deliver(h, tick.deadline_ns);
        fresh = true;
      }
      since_handoff = fresh ? 0 : since_handoff + 1;
      result.max_handoff_gap_ticks = std::max(result.max_handoff_gap_ticks, since_handoff);
      if (s.world) loop.SetTruth(tick_truth.At(tick.deadline_ns));
      loop.Tick(tick.tick, tick.deadline_ns, t0);
      rec.RecordTick(loop);
      bridge.PushState(loop);
      snap.Set(tick.deadline_ns, loop.sim().q(), loop.controller().result());
      robot_queue.TryPush(snap);
      const bool over = s.duration_ns > 0 && tick.deadline_ns - t0 + period_ns >= s.duration_ns;
      return !over && !(source_done.load() && frame_queue.Size() == 0 && handoff_queue.Size() == 0 && !s.world);
    });
    RevertRealtime(result.realtime);
    control_done.store(true);
  });
  const auto wall_start = std::chrono::steady_clock::now();
  control.join();
  capture.join();
  perceive.join();
  result.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  result.frames_dropped_queue = frames_dropped.load();
  result.handoffs_dropped = handoffs_dropped.load();
  console << "realtime: " << result.realtime.Describe() << "\n";
  return result;
}

nlohmann::json RunBlock(const RunSetup& s) {
  nlohmann::json run = {{"kind", "run"},
                        {"source", SourceKindName(s.options.source)},
                        {"input", s.options.input},
                        {"realtime", s.realtime},
                        {"model", s.options.model},
                        {"config_file", s.options.config_file},
                        {"config_text", s.config_text},
                        {"calibration", s.options.calibration},
                        {"targets", s.options.targets},
                        {"start_ns", s.start_ns}};
  if (s.options.duration_s) run["duration_s"] = *s.options.duration_s;
  // Replay from another working directory finds the dataset by its absolute path.
  if (s.options.source == SourceKind::kDataset) run["input_absolute"] = fs::absolute(s.options.input).lexically_normal().string();
  run["occlusion_avoidance"] = s.config.sim.occlusion_avoidance;
  run["walk"] = s.config.sim.walk;
  run["has_truth"] = s.has_truth;
  if (const std::optional<Eigen::Vector3d> p_B = FixedCameraInB(s)) run["gaze_origin_B"] = {p_B->x(), p_B->y(), p_B->z()};
  return run;
}

}  // namespace

const char* SourceKindName(SourceKind kind) {
  switch (kind) {
    case SourceKind::kDataset: return "dataset";
    case SourceKind::kCamera: return "camera";
    case SourceKind::kSim: return "sim";
  }
  return "sim";
}

nlohmann::json RunPipeline(const RunOptions& options, std::ostream& console) {
  RunSetup s = Setup(options);
  // Datasets and cameras: the camera is fixed in B and the robot stands; occlusion avoidance
  // is the sim's option (the config's sim block), and the gaze capsules start at the rig.
  const bool gaze_capsules = s.config.sim.occlusion_avoidance;
  ClosedLoop loop(s.model, s.config.controller, s.config.perception.tracking, s.q0, gaze_capsules, Walk(s));
  if (const std::optional<Eigen::Vector3d> p_B = FixedCameraInB(s)) loop.controller().SetGazeCapsuleOriginInB(*p_B);
  Recorder rec(s, loop, s.realtime);
  DdsBridge bridge(s, loop.controller());
  console << "run " << SourceKindName(options.source) << " '" << options.input << "' -> " << options.out
          << (s.realtime ? " (real time" : " (lockstep") << ", DDS " << (bridge.publisher ? bridge.description : "off")
          << ")\n";

  nlohmann::json summary;
  double wall_s = 0;
  if (s.realtime) {
    const RealtimeResult rt = RunRealtime(s, loop, rec, bridge, console);
    wall_s = rt.wall_s;
    summary["loop"] = LoopStatsJson(rt.loop);
    summary["deadline_misses"] = rt.loop.deadline_misses;
    summary["miss_fraction"] = rt.loop.miss_fraction();
    summary["lateness_us"] = DurationsJsonUs(rt.loop.lateness);
    summary["realtime"] = RealtimeJson(rt.realtime);
    summary["frames_dropped_queue"] = rt.frames_dropped_queue;
    summary["handoffs_dropped"] = rt.handoffs_dropped;
    summary["max_handoff_gap_ticks"] = rt.max_handoff_gap_ticks;
  } else {
    const LockstepResult ls = RunLockstep(s, loop, rec, bridge);
    wall_s = ls.wall_s;
    summary["deadline_misses"] = 0;  // lockstep: the simulated clock is never late
  }
  const bool stopped = StopRequested();
  summary["stopped_by_signal"] = stopped;
  summary["log_rows_dropped"] = rec.log().rows_dropped();
  rec.Close();
  summary["dds"] = bridge.Json();
  bridge.Close();

  const ClosedLoopMetrics& m = loop.metrics();
  summary["run"] = RunBlock(s);
  const nlohmann::json perception = rec.PerceptionJson();
  summary["frames"] = perception["frames"];
  summary["detection_rate"] = perception["detection_rate"];
  summary["tracking_rmse_m"] = perception["tracking_rmse_m"];
  summary["tracking_rmse_depth_ratio"] = perception["tracking_rmse_depth_ratio"];
  summary["target_visible_fraction"] = perception["target_visible_fraction"];
  summary["perception"] = perception;
  summary["ticks"] = m.ticks;
  summary["handoffs"] = m.handoffs;
  summary["min_distance_m"] = Finite(m.min_distance_m);
  summary["penetrations"] = m.penetrations;
  summary["min_gaze_clearance_m"] = Finite(m.min_gaze_clearance_m);
  summary["invalid_steps"] = m.invalid_steps;
  summary["joint_limit_violations"] = m.joint_limit_violations;
  summary["occlusion_state_changes"] = m.occlusion_state_changes;
  summary["occlusion_avoidance"] = gaze_capsules;
  summary["lost_target_ticks"] = m.lost_ticks;
  summary["step_time_us"] = DurationsJsonUs(m.step_time);
  nlohmann::json err = nlohmann::json::object(), true_err = nlohmann::json::object();
  for (std::size_t h = 0; h < kNumHands; ++h) {
    const char* hand = control::HandName(control::kHands[h]);
    err[hand] = m.error_ticks[h] > 0 ? nlohmann::json(m.error_sum_m[h] / static_cast<double>(m.error_ticks[h])) : nlohmann::json(nullptr);
    true_err[hand] = m.true_error_ticks[h] > 0 ? nlohmann::json(m.true_error_sum_m[h] / static_cast<double>(m.true_error_ticks[h])) : nlohmann::json(nullptr);
  }
  summary["hand_target_error_mean_m"] = err;          // hand vs its goal (the tracked target)
  summary["hand_true_target_error_mean_m"] = true_err;  // hand vs the true target
  summary["wall_s"] = wall_s;
  const double run_s = 1e-9 * static_cast<double>(m.ticks) * s.config.controller.dt * 1e9;
  summary["run_s"] = run_s;
  summary["real_time_factor"] = wall_s > 0 ? run_s / wall_s : 0.0;
  summary["video"] = {{"file", options.video ? "stereo.mp4" : ""}, {"codec", rec.video_codec()}, {"frames", rec.video_frames()}};
  summary["params"] = ControllerParamsJson(s.config.controller);
  summary["params"]["perception_rate_hz"] = s.config.perception_rate_hz;
  summary["params"]["perception_latency_s"] = s.config.perception_latency_s;
  summary["params"]["lost_policy"] = std::string(perception::LostTargetPolicyName(s.config.perception.tracking.lost_policy));
  WriteJsonFile(options.out + "/summary.json", summary);
  if (options.plots && m.ticks > 1) {
    try {
      PlotRun(options.out);
    } catch (const std::exception& e) {
      console << "plots: " << e.what() << "\n";
    }
  }
  // Single unreadable frames are dropped and the run goes on; a run that could use none of its
  // frames pointed at nothing, so it fails, its outputs kept for inspection.
  if (perception["frames"].get<std::int64_t>() == 0 && perception["dropped_frames"].get<std::int64_t>() > 0) {
    throw std::runtime_error(options.input + ": none of its " +
                             std::to_string(perception["dropped_frames"].get<std::int64_t>()) +
                             " frames could be used (the warnings above name each file and why); outputs in " +
                             options.out);
  }
  return summary;
}

void PrintRunSummary(const nlohmann::json& s, std::ostream& out) {
  const auto num = [](const nlohmann::json& v, int precision = 4) {
    if (!v.is_number()) return std::string("-");
    std::ostringstream text;
    text << std::setprecision(precision) << v.get<double>();
    return text.str();
  };
  const auto hands = [&](const nlohmann::json& v, double scale, const char* unit) {
    return "right " + (v.contains("right") && v["right"].is_number() ? num(scale * v["right"].get<double>()) : std::string("-")) +
           unit + ", left " + (v.contains("left") && v["left"].is_number() ? num(scale * v["left"].get<double>()) : std::string("-")) + unit;
  };
  const nlohmann::json& run = s["run"];
  out << "----------------------------------------------------------------------\n"
      << "pointguard run: " << run["source"].get<std::string>() << " '" << run["input"].get<std::string>() << "', "
      << (run["realtime"].get<bool>() ? "real time" : "lockstep") << (s["stopped_by_signal"].get<bool>() ? " (stopped by signal)" : "") << "\n"
      << "  time        " << num(s["run_s"]) << " s of run in " << num(s["wall_s"]) << " s wall (" << num(s["real_time_factor"], 3) << "x real time)\n"
      << "  perception  " << s["frames"] << " frames; detection rate " << hands(s["detection_rate"], 100, "%") << "\n"
      << "              tracking RMSE " << hands(s["tracking_rmse_m"], 1000, " mm") << "\n"
      << "  visibility  target_visible_fraction " << num(s["target_visible_fraction"]) << " (occlusion avoidance "
      << (s["occlusion_avoidance"].get<bool>() ? "on" : "off") << ", " << s["occlusion_state_changes"] << " capsule switches)\n"
      << "  control     " << s["ticks"] << " ticks; min distance " << num(s["min_distance_m"]) << " m; penetrations "
      << s["penetrations"] << "; joint-limit violations " << s["joint_limit_violations"] << "\n"
      << "              step " << num(s["step_time_us"]["median"]) << " us median, " << num(s["step_time_us"]["p99"]) << " us p99; deadline misses "
      << s["deadline_misses"];
  if (s.contains("lateness_us")) out << " (" << num(100 * s["miss_fraction"].get<double>(), 3) << "%), wake-up lateness p99 " << num(s["lateness_us"]["p99"]) << " us";
  out << "\n  hand error  to goal " << hands(s["hand_target_error_mean_m"], 1000, " mm") << "; to true target "
      << hands(s["hand_true_target_error_mean_m"], 1000, " mm") << "\n"
      << "  DDS         " << (s["dds"]["enabled"].get<bool>() ? s["dds"]["network"].get<std::string>() + ", " + std::to_string(s["dds"]["joint_states_written"].get<std::uint64_t>()) + " joint states written" : std::string("off")) << "\n"
      << "----------------------------------------------------------------------\n";
}

}  // namespace pointguard::app

namespace pointguard::app {
namespace {

SourceKind ParseSourceKind(const std::string& text, const std::string& where) {
  if (text == "dataset") return SourceKind::kDataset;
  if (text == "camera") return SourceKind::kCamera;
  if (text == "sim") return SourceKind::kSim;
  throw std::runtime_error(where + ": run.source: '" + text + "' is not dataset, camera or sim");
}

// A real-time run cannot be repeated from its sources (the timing was the machine's), so it
// re-runs the controller from the target stream it recorded: inputs.csv, at the ticks and
// times of log.csv.
void ReplayFromInputs(const ReplayRequest& request, const RunOptions& o, const nlohmann::json& run) {
  const std::string dir = request.recorded_dir;
  control::RobotModel model = LoadModel(o.model);
  RunConfig config;
  config.controller = control::ControllerConfig::FromModel(model);
  if (!o.config_file.empty()) ApplyRunConfigFile(o.config_file, config);
  // The controller exactly as the run had it (pointing defaults and the file included).
  for (const auto& [name, value] : request.summary.at("params").items()) {
    if (value.is_number()) config.controller.Set(name, value.get<double>());
  }
  config.sim.occlusion_avoidance = run.value("occlusion_avoidance", true);
  config.sim.walk = run.value("walk", false);
  if (o.duration_s) config.sim.duration_s = *o.duration_s;
  const Eigen::VectorXd q0 = InitialPosture(model);
  std::unique_ptr<SimWorld> world;
  if (o.source == SourceKind::kSim) world = std::make_unique<SimWorld>(model, config.sim, config.perception_rate_hz, o.input, q0);
  std::optional<robot_sim::WalkCommand> walk;
  if (world && config.sim.walk) {
    walk.emplace();
    walk->distance = 0.4;
  }
  ClosedLoop loop(model, config.controller, config.perception.tracking, q0, config.sim.occlusion_avoidance, walk);
  if (run.contains("gaze_origin_B")) {
    const auto& p = run.at("gaze_origin_B");
    loop.controller().SetGazeCapsuleOriginInB(Eigen::Vector3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()));
  }
  const bool has_truth = run.value("has_truth", false);
  const LogTable recorded = ReadCsvLog(dir + "/log.csv");
  const LogTable inputs = ReadCsvLog(dir + "/inputs.csv");
  const std::vector<std::int64_t> ticks = recorded.Int64s("tick"), times = recorded.Int64s("t_ns");
  const std::vector<std::int64_t> input_tick = inputs.Int64s("tick"), input_now = inputs.Int64s("now_ns");
  std::vector<std::vector<double>> X(12);
  for (int k = 0; k < 12; ++k) X[static_cast<std::size_t>(k)] = inputs.Doubles("X_WF_" + std::to_string(k));
  struct HandColumns {
    std::vector<std::int64_t> has, id, initialized, t_ns;
    std::array<std::vector<double>, 6> x;
  };
  std::array<HandColumns, 2> hands;
  for (std::size_t h = 0; h < 2; ++h) {
    const std::string p = h == 0 ? "right_" : "left_";
    hands[h].has = inputs.Int64s(p + "has");
    hands[h].id = inputs.Int64s(p + "id");
    hands[h].initialized = inputs.Int64s(p + "initialized");
    hands[h].t_ns = inputs.Int64s(p + "t_ns");
    for (int k = 0; k < 6; ++k) hands[h].x[static_cast<std::size_t>(k)] = inputs.Doubles(p + "x" + std::to_string(k));
  }
  const std::int64_t start_ns = run.at("start_ns").get<std::int64_t>();
  CsvLogWriter log(request.out_dir + "/log.csv", LogSchema(loop.LogColumns(has_truth)));
  std::size_t next = 0;
  for (std::size_t r = 0; r < recorded.rows(); ++r) {
    for (; next < inputs.rows() && input_tick[next] <= ticks[r]; ++next) {
      TargetHandoff h;
      for (int row = 0; row < 3; ++row) {
        for (int k = 0; k < 3; ++k) h.X_WF.linear()(row, k) = X[static_cast<std::size_t>(3 * row + k)][next];
      }
      for (int k = 0; k < 3; ++k) h.X_WF.translation()[k] = X[static_cast<std::size_t>(9 + k)][next];
      for (std::size_t hand = 0; hand < 2; ++hand) {
        h.has_track[hand] = hands[hand].has[next] != 0;
        perception::TargetTrack& t = h.tracks[hand];
        t.id = static_cast<int>(hands[hand].id[next]);
        t.hand = hand == 0 ? datasets::Hand::kRight : datasets::Hand::kLeft;
        t.initialized = hands[hand].initialized[next] != 0;
        t.t_ns = hands[hand].t_ns[next];
        for (int k = 0; k < 6; ++k) t.x[k] = hands[hand].x[static_cast<std::size_t>(k)][next];
      }
      loop.Deliver(h, input_now[next]);
    }
    if (world) {
      const auto X_WT = world->TargetPoses(1e-9 * static_cast<double>(times[r] - start_ns));
      loop.SetTruth({X_WT[0].translation(), X_WT[1].translation()});
    }
    loop.Tick(ticks[r], times[r], start_ns);
    if (LogRow* row = log.BeginRow()) {
      loop.FillRow(*row, has_truth);
      log.CommitRow();
    }
  }
  log.Close();
}

// The recorded dataset: as recorded (from the working directory the run had), then its
// absolute path, then relative to the run directory.
std::string ResolveRecordedDataset(const ReplayRequest& request, const nlohmann::json& run, const std::string& where) {
  const std::string input = run.value("input", "");
  std::vector<fs::path> tried = {fs::path(input)};
  if (run.contains("input_absolute")) tried.push_back(run["input_absolute"].get<std::string>());
  if (fs::path(input).is_relative()) tried.push_back(fs::path(request.recorded_dir) / input);
  std::string list;
  for (const fs::path& path : tried) {
    std::error_code error;
    if (fs::is_directory(path, error)) return path.string();
    list += (list.empty() ? "" : ", ") + path.string();
  }
  throw std::runtime_error(where + ": run.input: the recorded dataset '" + input + "' is not a directory (tried " + list +
                           "); replay needs the dataset the run read");
}

void ReplayRun(const ReplayRequest& request) {
  const nlohmann::json& run = request.summary.at("run");
  const std::string where = request.recorded_dir + "/summary.json";
  RunOptions o;
  o.source = ParseSourceKind(run.value("source", ""), where);
  o.input = run.value("input", "");
  if (o.source == SourceKind::kDataset) o.input = ResolveRecordedDataset(request, run, where);
  o.model = run.value("model", "");
  o.calibration = run.value("calibration", "");
  o.targets = run.value("targets", "");
  o.out = request.out_dir;
  o.no_dds = true;
  o.video = false;
  o.plots = false;
  if (run.contains("duration_s")) o.duration_s = run["duration_s"].get<double>();
  o.occlusion_avoidance = run.value("occlusion_avoidance", true);
  o.walk = run.value("walk", false);
  const std::string config_text = run.value("config_text", "");
  if (!config_text.empty()) {
    o.config_file = request.out_dir + "/config.yaml";
    std::ofstream(o.config_file) << config_text;
  }
  if (run.value("realtime", false)) {
    ReplayFromInputs(request, o, run);
    return;
  }
  if (request.summary.value("stopped_by_signal", false)) o.max_ticks = request.summary.at("ticks").get<std::int64_t>();
  std::ostringstream quiet;
  RunPipeline(o, quiet);
}

}  // namespace

bool RegisterRunReplay() { return RegisterReplayKind("run", ReplayRun); }

}  // namespace pointguard::app
