#pragma once
// The parameters of `pointguard run`, and the YAML file (--config) that overrides them.
//
//   controller:            any ControllerConfig field by name (d_a, task_gain, ...), and
//     mode: multi-pair     "paper" | "multi-pair"
//   perception:
//     rate_hz: 10          sim camera rate [Hz] (datasets and cameras bring their own)
//     latency_ms: 60       modelled capture-to-result latency of lockstep runs [ms]
//     lost_policy: hold_last         | return_to_rest
//     roi_tracking: true   full_frame_every: 10   roi_margin_px: 12
//     min_decision_margin, max_epipolar_error_px, max_fit_rms_px, quad_decimate   (detection)
//     acceleration_noise, coast_after_s, lost_after_s, max_extrapolation_s, gate_chi2 (tracker)
//   dds:
//     enabled: true        domain_id: 0        config: FILE_OR_XML   (default: loopback)
//   sim:
//     duration_s: 12  seed: 1  noise_sigma: 0  walk: false  occlusion_avoidance: true
//
// Every error names the file, the field path and the offending value, e.g.
// "run.yaml: controller.d_a: 'abc' is not a number".
#include <cstdint>
#include <filesystem>
#include <string>

#include "pointguard/control/controller.h"
#include "pointguard/app/pipeline/lost_target.h"
#include "pointguard/perception/target_perception.h"

namespace pointguard::app {

struct SimSettings {
  double duration_s = 12.0;        // [s]
  std::uint64_t seed = 1;          // textures and sensor noise
  double noise_sigma = 0.0;        // sensor noise [grey levels]
  bool walk = false;               // walk 0.4 m forward while pointing (paper exp. 4 walks 1.5 m)
  bool occlusion_avoidance = true; // the gaze-line capsules (paper exp. 8)
  int width_px = 640;
  int height_px = 480;
};

struct DdsSettings {
  bool enabled = true;
  std::uint32_t domain_id = 0;
  std::string config;  // --dds-config form: empty = CYCLONEDDS_URI or the shipped loopback
};

struct RunConfig {
  control::ControllerConfig controller;
  perception::TargetPerceptionSettings perception;
  double perception_rate_hz = 10.0;   // [Hz] of the simulated cameras
  double perception_latency_s = 0.06; // [s] capture to result, in lockstep
  LostTargetPolicy lost_policy = LostTargetPolicy::kHoldLast;  // the file's perception.lost_policy
  DdsSettings dds;
  SimSettings sim;
};

// Applies the YAML file at `path` over `config` (fields absent from the file keep their
// values). Throws std::runtime_error naming the file, field and value for an unreadable file,
// a syntax error, an unknown field or a bad value, and the controller's and perception's own
// validation errors prefixed with the file name.
void ApplyRunConfigFile(const std::filesystem::path& path, RunConfig& config);
// The text of the config file at `path`. Throws std::runtime_error naming it when it is missing,
// a directory or another non-file (an ifstream opens a directory and reads nothing), or unreadable.
std::string ReadRunConfigText(const std::filesystem::path& path);
// The same on YAML text; `source` names it in messages.
void ApplyRunConfigText(const std::string& yaml_text, const std::string& source, RunConfig& config);

}  // namespace pointguard::app
