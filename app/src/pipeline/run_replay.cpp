// `pointguard replay` of a run: a lockstep run re-runs from its sources, a real-time run from
// the hand-offs it recorded.
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "pointguard/app/pipeline/closed_loop.h"
#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/record/handoff_csv.h"
#include "pointguard/app/record/replay.h"
#include "run_setup.h"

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
  // Switches are booleans and the mode a name in the JSON: all three kinds are replayed.
  for (const auto& [name, value] : request.summary.at("params").items()) {
    if (value.is_number()) config.controller.Set(name, value.get<double>());
    if (value.is_boolean()) config.controller.Set(name, value.get<bool>() ? 1.0 : 0.0);
    if (name == "mode" && value.is_string() && !control::ParseAvoidanceMode(value.get<std::string>(), config.controller.mode)) {
      throw std::runtime_error(dir + "/summary.json: params.mode: '" + value.get<std::string>() + "' is not paper, multi-pair or qp");
    }
  }
  config.sim.occlusion_avoidance = run.value("occlusion_avoidance", true);
  config.sim.walk = run.value("walk", false);
  if (o.duration_s) config.sim.duration_s = *o.duration_s;
  const Eigen::VectorXd q0 = InitialPosture(model);
  std::unique_ptr<SimWorld> world;
  if (o.source == SourceKind::kSim) world = std::make_unique<SimWorld>(model, config.sim, config.perception_rate_hz, o.input, q0);
  const std::optional<robot_sim::WalkCommand> walk = RunWalk(world != nullptr, config.sim.walk);
  ClosedLoop loop(model, config.controller, config.perception.tracking, config.lost_policy, q0,
                  config.sim.occlusion_avoidance, walk);
  if (run.contains("gaze_origin_B")) {
    const auto& p = run.at("gaze_origin_B");
    loop.controller().SetGazeCapsuleOriginInB(Eigen::Vector3d(p.at(0).get<double>(), p.at(1).get<double>(), p.at(2).get<double>()));
  }
  const bool has_truth = run.value("has_truth", false);
  const LogTable recorded = ReadCsvLog(dir + "/log.csv");
  const std::vector<RecordedHandoff> inputs = ReadHandoffs(ReadCsvLog(dir + "/inputs.csv"));
  const std::vector<std::int64_t> ticks = recorded.Int64s("tick"), times = recorded.Int64s("t_ns");
  const std::int64_t start_ns = run.at("start_ns").get<std::int64_t>();
  CsvLogWriter log(request.out_dir + "/log.csv", LogSchema(loop.LogColumns(has_truth)));
  std::size_t next = 0;
  for (std::size_t r = 0; r < recorded.rows(); ++r) {
    for (; next < inputs.size() && inputs[next].tick <= ticks[r]; ++next) loop.Deliver(inputs[next].handoff, inputs[next].now_ns);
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
  namespace fs = std::filesystem;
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
