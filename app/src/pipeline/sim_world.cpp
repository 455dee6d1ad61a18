#include "pointguard/app/pipeline/sim_world.h"

#include <algorithm>

#include "pointguard/robot_sim/head_rig.h"

namespace pointguard::app {

namespace {
constexpr std::array<int, 2> kSimTagIds = {0, 1};  // right hand's, left hand's (as `generate`)
}

SimWorld::SimWorld(const control::RobotModel& model, const SimSettings& settings, double rate_hz,
                   const std::string& motion, const Eigen::VectorXd& q0)
    : model_(model), ws_(model) {
  control::ForwardKinematics(model, q0, ws_);
  rig_ = robot_sim::HumanoidHeadRig(settings.width_px, settings.height_px, rate_hz, model, ws_);
  const Eigen::Vector3d p_BC = rig_.CentreInB();
  motion_ = std::make_unique<robot_sim::TargetMotion>(motion, settings.seed, settings.duration_s, ws_.X_WB() * p_BC);
  robot_sim::RenderSettings render;
  render.noise_sigma = settings.noise_sigma;
  targets_ = {render.tag_family, render.tag_size_m,
              {{kSimTagIds[0], datasets::Hand::kRight}, {kSimTagIds[1], datasets::Hand::kLeft}}};
  renderer_ = std::make_unique<robot_sim::StereoRenderer>(
      rig_, render, robot_sim::MakeBackground(robot_sim::DefaultBackgroundPhoto(), settings.seed));
  scene_.targets.resize(2);
}

SimWorld::~SimWorld() = default;

const robot_sim::RenderSettings& SimWorld::render_settings() const { return renderer_->settings(); }

SimCapture SimWorld::Render(double t_s, const Eigen::VectorXd& q, std::uint64_t noise_seed,
                            datasets::StereoFrame& frame) {
  control::ForwardKinematics(model_, q, ws_);
  const Eigen::Isometry3d& X_WB = ws_.X_WB();
  SimCapture capture;
  capture.X_WT = TargetPoses(t_s);
  capture.X_WC0 = X_WB * robot_sim::HeadCameraPose(model_, ws_);
  // The renderer's "B" is W here: occluders, targets and the camera all given in W.
  scene_.occluders = robot_sim::RobotOccluders(model_, ws_);
  for (robot_sim::Occluder& o : scene_.occluders) {
    o.p_BA = X_WB * o.p_BA;
    o.p_BB = X_WB * o.p_BB;
  }
  for (std::size_t i = 0; i < 2; ++i) scene_.targets[i] = {kSimTagIds[i], capture.X_WT[i]};
  robot_sim::StereoView view = renderer_->Render(scene_, capture.X_WC0, noise_seed);
  for (std::size_t i = 0; i < 2; ++i) {
    const robot_sim::TargetView& l = view.left.targets[i];
    const robot_sim::TargetView& r = view.right.targets[i];
    // Hidden by the robot: some of the black square is behind the robot's own body in some eye
    // (another card in front does not count: that is the world, not the robot).
    capture.hidden[i] = (l.visibility == datasets::Visibility::kOccluded && l.occluder_fraction > 0) ||
                        (r.visibility == datasets::Visibility::kOccluded && r.occluder_fraction > 0);
    capture.visible[i] = l.visibility == datasets::Visibility::kVisible &&
                         r.visibility == datasets::Visibility::kVisible;
    capture.in_view[i] = l.visibility != datasets::Visibility::kOutOfView &&
                         r.visibility != datasets::Visibility::kOutOfView;
  }
  frame.left = view.left.image;
  frame.right = view.right.image;
  return capture;
}

}  // namespace pointguard::app
