#include "pointguard/app/pipeline/run_pipeline.h"

#include <optional>
#include <stdexcept>
#include <string>

#include "drivers.h"
#include "pointguard/app/plot/run_plots.h"
#include "pointguard/app/record/summary.h"
#include "pointguard/app/runtime/stop_signal.h"
#include "run_setup.h"
#include "run_summary.h"

namespace pointguard::app {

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
  ClosedLoop loop(s.model, s.config.controller, s.config.perception.tracking, s.config.lost_policy, s.q0,
                  s.config.sim.occlusion_avoidance,
                  RunWalk(s.world != nullptr, s.config.sim.walk));
  if (const std::optional<Eigen::Vector3d> p_B = FixedCameraInB(s)) loop.controller().SetGazeCapsuleOriginInB(*p_B);
  Recorder rec(s.model, *s.perception,
               {.out = s.options.out, .log_columns = loop.LogColumns(s.has_truth), .threaded = s.realtime,
                .video = s.options.video, .video_codec = s.options.video_codec, .has_truth = s.has_truth,
                .truth_has_visibility = s.world != nullptr || s.reader != nullptr, .start_ns = s.start_ns});
  DdsBridge bridge({.enabled = !s.options.no_dds && s.config.dds.enabled, .domain_id = s.config.dds.domain_id,
                    .config = s.config.dds.config},
                   s.model, loop.controller(),
                   s.world ? view::HeadCameraMount(s.model) : view::FixedCameraMount(s.model, s.perception->rig()));
  console << "run " << SourceKindName(options.source) << " '" << options.input << "' -> " << options.out
          << (s.realtime ? " (real time" : " (lockstep") << ", DDS " << (bridge.enabled() ? bridge.description() : "off")
          << ")\n";

  nlohmann::json summary = s.realtime ? DriverJson(RunRealtime(s, loop, rec, bridge, console))
                                      : DriverJson(RunLockstep(s, loop, rec, bridge));
  summary["stopped_by_signal"] = StopRequested();
  summary["log_rows_dropped"] = rec.log().rows_dropped();
  rec.Close();
  summary["dds"] = bridge.Json();
  bridge.Close();
  AddRunSummary(s, loop, rec, summary);
  WriteJsonFile(options.out + "/summary.json", summary);
  if (options.plots && loop.loop_metrics().ticks > 1) {
    try {
      PlotRun(options.out);
    } catch (const std::exception& e) {
      console << "plots: " << e.what() << "\n";
    }
  }
  // Single unreadable frames are dropped and the run goes on; a run that could use none of its
  // frames pointed at nothing, so it fails, its outputs kept for inspection.
  const nlohmann::json& perception = summary["perception"];
  if (perception["frames"].get<std::int64_t>() == 0 && perception["dropped_frames"].get<std::int64_t>() > 0) {
    throw std::runtime_error(options.input + ": none of its " +
                             std::to_string(perception["dropped_frames"].get<std::int64_t>()) +
                             " frames could be used (the warnings above name each file and why); outputs in " +
                             options.out);
  }
  return summary;
}

}  // namespace pointguard::app
