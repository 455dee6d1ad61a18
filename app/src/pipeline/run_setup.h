#pragma once
// The set-up of a `pointguard run`, shared by its drivers (lockstep, real time), its summary
// and its replay: the model, the config, the source, perception and the time base.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "pointguard/app/pipeline/perception_stage.h"
#include "pointguard/app/pipeline/run_config.h"
#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/pipeline/sim_world.h"
#include "pointguard/control/robot_model.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/frame_source.h"
#include "pointguard/robot_sim/walking.h"

namespace pointguard::app {

// Sim runs start where `generate` datasets do, so both kinds of run share a time base.
inline constexpr std::int64_t kSimStartNs = 1'600'000'000'000'000'000;

// The robot's posture at the start: rest, head tilted down to the workspace (as `generate`).
Eigen::VectorXd InitialPosture(const control::RobotModel& model);
// The model at `path`, or robot_sim/models/humanoid.yaml when empty.
control::RobotModel LoadModel(const std::string& path);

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

// Reads the config, the source and the model; throws std::runtime_error naming the file,
// field or input that is wrong.
RunSetup Setup(const RunOptions& o);

// Datasets and cameras see from a rig fixed in B (T_BS): the midpoint of its two cameras,
// where the gaze capsules start. The sim's cameras are in the head: nullopt.
std::optional<Eigen::Vector3d> FixedCameraInB(const RunSetup& s);

// The sim's walk (config sim.walk): a few steps towards the targets, which stay ahead in W.
// Datasets and cameras never walk: their rig is fixed in B.
std::optional<robot_sim::WalkCommand> RunWalk(bool sim, bool walk);

}  // namespace pointguard::app
