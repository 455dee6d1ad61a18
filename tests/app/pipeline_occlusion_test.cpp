// Occlusion avoidance end to end (issue 8, section 6): on the demo's scenario in closed-loop
// sim, the gaze capsules keep every target visible in every perception frame; without them
// the robot's own arms hide the targets. And the capsule's size is the geometry it claims.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include <Eigen/Geometry>

#include "pointguard/app/pipeline/pointing.h"
#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/record/csv_reader.h"
#include "pointguard/robot_sim/head_rig.h"
#include "pointguard/robot_sim/stereo_renderer.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

// Distance from p to the segment [a, b].
double DistanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (p - (a + s * ab)).norm();
}

TEST(Pointing, PrintedTagIsTheFamilyBitmapAroundTheBlackBorder) {
  // tag36h11: an 8-cell black border inside a 10-cell bitmap; 8 cm black -> 10 cm printed.
  EXPECT_NEAR(PrintedTagHalfDiagonalM({"tag36h11", 0.08, {}}), 0.05 * std::sqrt(2.0), 1e-12);
  EXPECT_THROW(PrintedTagHalfDiagonalM({"tag36h11", 0.0, {}}), std::invalid_argument);
  EXPECT_THROW(PrintedTagHalfDiagonalM({"tag99h99", 0.08, {}}), std::invalid_argument);
}

TEST(Pointing, GazeCapsuleHoldsEverySightLineFromBothEyesToThePrintedTag) {
  const datasets::TargetsDescription targets{"tag36h11", 0.08, {}};
  const calibration::StereoRig rig = robot_sim::HumanoidHeadRig(640, 480, 10.0, Eigen::Isometry3d::Identity(),
                                                                 Eigen::Vector3d::Zero());
  control::ControllerConfig config;
  ApplyPointingDefaults(targets, rig, true, config);
  EXPECT_EQ(config.gaze_margin, 0.0) << "the capsule must run up to the card";
  EXPECT_EQ(config.grasp_radius, 0.0) << "a pointing hand never grasps, so the capsule never switches off";
  EXPECT_EQ(config.torso_rotation_mobility, 0.0) << "head-mounted cameras keep the upper body upright";
  const double radius = config.gaze_radius - kGazeTrackingMarginM;
  const double r_tag = PrintedTagHalfDiagonalM(targets);
  // The capsule starts at the midpoint of the eyes (the model's camera point) and ends at the
  // tag centre; sample tags in any orientation at 0.3-1.5 m and lines from either eye.
  const Eigen::Vector3d p_C0 = rig.X_BC0.translation(), p_C1 = rig.X_BC1.translation();
  const Eigen::Vector3d p_camera = 0.5 * (p_C0 + p_C1);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  double worst = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d direction = Eigen::Vector3d(unit(rng), unit(rng), 1.0).normalized();
    const Eigen::Vector3d p_tag = p_camera + (0.9 + 0.6 * unit(rng)) * direction;
    const Eigen::Quaterniond R_tag = Eigen::Quaterniond::UnitRandom();
    // A corner of the printed square (the farthest points from its centre).
    const double h = r_tag / std::sqrt(2.0);
    const Eigen::Vector3d corner = p_tag + R_tag * Eigen::Vector3d(unit(rng) > 0 ? h : -h, unit(rng) > 0 ? h : -h, 0);
    const Eigen::Vector3d& eye = trial % 2 == 0 ? p_C0 : p_C1;
    for (double s = 0; s <= 1.0; s += 0.05) {
      worst = std::max(worst, DistanceToSegment(eye + s * (corner - eye), p_camera, p_tag));
    }
  }
  EXPECT_LE(worst, radius + 1e-9) << "a line of sight leaves the capsule by " << worst - radius << " m";
  EXPECT_GT(worst, 0.95 * radius) << "the radius is the bound, not a loose guess";
}

// What "hidden by the robot" means: the renderer's occluder_fraction counts the black-square
// pixels behind an Occluder (the robot's primitives) only, never those behind another card.
TEST(Pointing, OnlyTheRobotsPrimitivesCountAsHidingATarget) {
  calibration::StereoRig rig;
  for (calibration::CameraModel* camera : {&rig.cam0, &rig.cam1}) {
    camera->width_px = 320;
    camera->height_px = 240;
    camera->fu = camera->fv = 500;
    camera->cu = 159.5;
    camera->cv = 119.5;
  }
  rig.X_BC1.translation() = Eigen::Vector3d(0.065, 0, 0);
  robot_sim::StereoRenderer renderer(rig, {}, robot_sim::Background{});
  const auto at = [](double x, double z) {
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.translation() = Eigen::Vector3d(x, 0, z);
    return X;
  };
  robot_sim::Scene scene;
  scene.targets.push_back({1, at(0, 1.2)});
  scene.targets.push_back({2, at(0.03, 0.7)});  // a nearer card over most of the first
  const robot_sim::TargetView behind_card = renderer.Render(scene, 0).left.targets[0];
  EXPECT_EQ(behind_card.visibility, datasets::Visibility::kOccluded);
  EXPECT_EQ(behind_card.occluder_fraction, 0.0) << "a card is the world, not the robot";
  scene.targets.pop_back();
  scene.occluders.push_back({Eigen::Vector3d(-0.05, 0, 0.6), Eigen::Vector3d(0.05, 0, 0.6), 0.01, 0.8});
  const robot_sim::TargetView behind_arm = renderer.Render(scene, 0).left.targets[0];
  EXPECT_EQ(behind_arm.visibility, datasets::Visibility::kOccluded);
  EXPECT_GT(behind_arm.occluder_fraction, 0.1);
  EXPECT_NEAR(behind_arm.occluder_fraction, 1.0 - behind_arm.visible_fraction, 1e-12)
      << "with only the robot in front, every hidden pixel is the robot's";
}

RunOptions DemoScenario(const std::string& out, bool occlusion_avoidance, const std::string& config_file = "") {
  RunOptions o;
  o.config_file = config_file;
  o.source = SourceKind::kSim;
  o.input = "arc";  // the demo's scenario, at twice its speed
  o.out = out;
  o.duration_s = 6.0;
  o.occlusion_avoidance = occlusion_avoidance;
  o.no_dds = true;
  o.video = false;
  o.plots = false;
  return o;
}

// Reaching for the cards (pointing off) is the hard case for the lines of sight: the hands
// go towards the targets, into the cameras' view, and rest against the capsules.
TEST(PipelineOcclusion, AvoidanceKeepsEveryTargetVisibleWhereTheArmsOtherwiseHideThem) {
  pointguard::testing::ScratchDir dir;
  const std::string reaching = dir.File("reaching.yaml");
  std::ofstream(reaching) << "controller: {pointing: 0}\n";
  std::ostringstream console;
  const nlohmann::json on = RunPipeline(DemoScenario(dir.File("on"), true, reaching), console);
  const nlohmann::json off = RunPipeline(DemoScenario(dir.File("off"), false, reaching), console);
  ASSERT_EQ(on["params"]["pointing"], false);
  ASSERT_TRUE(on["target_visible_fraction"].is_number());
  ASSERT_TRUE(off["target_visible_fraction"].is_number());
  EXPECT_EQ(on["target_visible_fraction"].get<double>(), 1.0)
      << "with occlusion avoidance every perception frame must show both targets unhidden by the robot";
  for (const auto& target : on["perception"]["targets"]) {
    EXPECT_EQ(target["hidden_by_robot_frames"], 0) << "target " << target["id"];
    EXPECT_EQ(target["fully_visible_frames"], target["frames"]) << "target " << target["id"] << " left the view";
  }
  EXPECT_EQ(on["lost_target_ticks"], 0) << "a visible target is never lost";
  EXPECT_LT(off["target_visible_fraction"].get<double>(), 0.9)
      << "without the capsules the arms must hide a target on this scenario, or the test proves nothing";
  EXPECT_GT(off["lost_target_ticks"].get<std::int64_t>(), 0);
  for (const nlohmann::json* run : {&on, &off}) {
    EXPECT_EQ((*run)["penetrations"], 0);
    EXPECT_GT((*run)["min_distance_m"].get<double>(), 0.0);
  }
  // The capsules are not the robot: the arms touch them (that is their job), never penetrate.
  ASSERT_TRUE(on["min_gaze_clearance_m"].is_number());
  EXPECT_GT(on["min_gaze_clearance_m"].get<double>(), 0.0);
  EXPECT_LT(on["min_gaze_clearance_m"].get<double>(), 0.04) << "the arms never came near a line of sight";
  EXPECT_TRUE(off["min_gaze_clearance_m"].is_null()) << "no capsule, no clearance";
  // Perception's bound on clean images: tracking RMSE <= 0.2 % of the depth.
  for (const char* hand : {"right", "left"}) {
    EXPECT_LE(on["tracking_rmse_depth_ratio"][hand].get<double>(), 0.002) << hand;
  }
  // A hand resting against a gaze capsule rests: the blending coefficient's total variation
  // per second once the hands are against the lines of sight. With goals stepping at the 10 Hz
  // perception rate it was 2.5 /s here (a 10 Hz ripple of about +-0.1 in f); with the goal
  // following the track's prediction every tick it is 0.3 /s.
  const LogTable log = ReadCsvLog(dir.File("on") + "/log.csv");
  const std::vector<double> t_ns = log.Doubles("t_ns"), f = log.Doubles("f_d");
  double variation = 0.0, t0 = -1.0, t1 = 0.0;
  for (std::size_t i = 1; i < f.size(); ++i) {
    if (t_ns[i] < 2e9) continue;
    if (t0 < 0.0) t0 = t_ns[i];
    t1 = t_ns[i];
    variation += std::abs(f[i] - f[i - 1]);
  }
  ASSERT_GT(t1 - t0, 1e9);
  std::printf("f(d) total variation after 2 s: %.3f per second\n", variation / ((t1 - t0) * 1e-9));
  EXPECT_LT(variation / ((t1 - t0) * 1e-9), 0.8) << "f(d) ripples: the hands do not rest against the capsules";
}

// The demo's configuration: the cards are beyond the arms' reach, so the hands point at them
// (control/pointing.h) from outside the lines of sight.
TEST(PipelineOcclusion, PointingAtCardsOutOfReachKeepsThemVisibleWithinFiveDegrees) {
  pointguard::testing::ScratchDir dir;
  std::ostringstream console;
  const nlohmann::json run = RunPipeline(DemoScenario(dir.File("run"), true), console);
  ASSERT_EQ(run["params"]["pointing"], true);
  EXPECT_EQ(run["target_visible_fraction"].get<double>(), 1.0);
  EXPECT_EQ(run["lost_target_ticks"], 0);
  EXPECT_EQ(run["penetrations"], 0);
  for (const char* hand : {"right", "left"}) {
    const nlohmann::json& error = run["pointing_true_error_deg"][hand];
    ASSERT_TRUE(error["median"].is_number()) << hand;
    std::printf("%s hand pointing error: median %.3f, p95 %.2f degrees\n", hand, error["median"].get<double>(),
                error["p95"].get<double>());
    EXPECT_LE(error["median"].get<double>(), 5.0) << hand;
    EXPECT_GT(error["ticks"].get<std::int64_t>(), 0) << hand;
  }
}

}  // namespace
}  // namespace pointguard::app
