#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/app/runtime/stop_signal.h"

#include <chrono>
#include <cmath>
#include <ctime>
#include <memory>
#include <stdexcept>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/calibration/sensor_yaml.h"
#include "pointguard/control/kinematics.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/robot_sim/head_rig.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/stereo_renderer.h"
#include "pointguard/robot_sim/target_motion.h"

namespace pointguard::app {

namespace {

using WallClock = std::chrono::steady_clock;

// 2020-09-13T12:26:40Z: EuRoC-like absolute nanosecond stamps, the same on every run.
constexpr std::int64_t kStartNs = 1'600'000'000'000'000'000;
constexpr std::array<int, 2> kTagIds = {0, 1};  // right hand's, left hand's

double Seconds(WallClock::duration d) { return std::chrono::duration<double>(d).count(); }

void Validate(const GenerateOptions& o) {
  const auto fail = [](const std::string& option, const std::string& value, const std::string& what) {
    throw std::invalid_argument(option + ": " + value + " " + what);
  };
  if (!(o.rate_hz > 0) || o.rate_hz > 1000) fail("--rate", std::to_string(o.rate_hz), "Hz is not in (0, 1000]");
  if (!(o.duration_s > 0) || o.duration_s > 3600) fail("--duration", std::to_string(o.duration_s), "s is not in (0, 3600]");
  if (!(o.exposure_s >= 0) || o.exposure_s * o.rate_hz > 1) {
    fail("--exposure", std::to_string(o.exposure_s), "s is not in [0, 1 / rate]");
  }
  if (!(o.tag_size_m > 0) || o.tag_size_m > 1) fail("--tag-size", std::to_string(o.tag_size_m), "m is not in (0, 1]");
}

// The rig of `dir`'s two sensor.yaml files, mounted where `head` is: its midpoint at the head
// rig's, C0 turned as the head's C0 (the file's T_BS names another body's frame).
calibration::StereoRig MountedRig(const std::filesystem::path& dir, const calibration::StereoRig& head) {
  calibration::StereoRig rig = calibration::ReadStereoRig(dir / "cam0" / "sensor.yaml", dir / "cam1" / "sensor.yaml");
  const Eigen::Isometry3d X_C0C1 = rig.X_C0C1();
  Eigen::Isometry3d X_BM = head.X_BC0;  // the midpoint frame, turned as C0
  X_BM.translation() = head.CentreInB();
  // C0 sits half the baseline from the midpoint, against the direction to C1.
  rig.X_BC0 = X_BM * Eigen::Translation3d(-0.5 * X_C0C1.translation());
  rig.X_BC1 = rig.X_BC0 * X_C0C1;
  rig.rate_hz = head.rate_hz;
  return rig;
}

}  // namespace

struct SyntheticSequence::Impl {
  GenerateOptions options;
  control::RobotModel model;
  calibration::StereoRig rig;
  datasets::TargetsDescription targets;
  std::unique_ptr<robot_sim::TargetMotion> motion;
  std::unique_ptr<robot_sim::StereoRenderer> renderer;
  robot_sim::Scene scene;
  std::size_t frames = 0;

  explicit Impl(const GenerateOptions& o)
      : options(o),
        model(robot_sim::LoadRobotModel(o.robot_model.empty() ? robot_sim::DefaultRobotModelPath()
                                                              : o.robot_model)) {
    Validate(o);
    // The robot at its generation posture: cameras on its head, its body as occluders.
    control::KinematicsWorkspace ws(model);
    const bool occluded = o.scenario == "occluded";
    const Eigen::VectorXd q = occluded ? robot_sim::RestWith(model, robot_sim::kOccludedPosture)
                                       : robot_sim::GeneratePosture(model);
    control::ForwardKinematics(model, q, ws);
    rig = robot_sim::HumanoidHeadRig(o.width_px, o.height_px, o.rate_hz, model, ws);
    if (!o.rig_dir.empty()) rig = MountedRig(o.rig_dir, rig);
    const Eigen::Vector3d p_BC = rig.CentreInB();
    Eigen::Vector3d p_B_hand = Eigen::Vector3d::Zero();
    if (occluded) {
      const control::Segment& hand =
          model.segments()[static_cast<std::size_t>(model.SegmentIndex("r_hand"))];
      const control::Primitive& primitive = hand.primitives.front();
      p_B_hand = ws.X_BL(hand.link) * (0.5 * (primitive.a + primitive.b));
    }
    const Eigen::Vector3d zhat_BC = (rig.X_BC0.linear() * Eigen::Vector3d::UnitZ()).normalized();
    motion = std::make_unique<robot_sim::TargetMotion>(o.scenario, o.seed, o.duration_s, p_BC, p_B_hand,
                                                       zhat_BC);

    robot_sim::RenderSettings settings;
    settings.tag_size_m = o.tag_size_m;
    settings.noise_sigma = o.noise_sigma;
    settings.blur_sigma_px = o.blur_sigma_px;
    settings.gain = o.gain;
    // The default photo is optional (opencv-doc), with a procedural wall instead; a photo the
    // user names must be there.
    if (!o.background_photo.empty()) {
      const std::string photo = o.background_photo.string();
      if (!std::filesystem::is_regular_file(o.background_photo)) {
        throw std::runtime_error("--background: '" + photo + "': no such file");
      }
      if (cv::imread(photo, cv::IMREAD_GRAYSCALE).empty()) {
        throw std::runtime_error("--background: '" + photo + "': cannot read the image");
      }
    }
    robot_sim::Background background = robot_sim::MakeBackground(
        o.background_photo.empty() ? robot_sim::DefaultBackgroundPhoto() : o.background_photo, o.seed);
    // step_away goes out to 3 m from the cameras: the wall stands behind that.
    if (o.scenario == "step_away") background.wall_x_m = 4.5;
    renderer = std::make_unique<robot_sim::StereoRenderer>(rig, settings, std::move(background));
    scene.occluders = robot_sim::RobotOccluders(model, ws);
    scene.targets.resize(2);
    targets = {settings.tag_family, settings.tag_size_m,
               {{kTagIds[0], datasets::Hand::kRight}, {kTagIds[1], datasets::Hand::kLeft}}};
    frames = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(o.duration_s * o.rate_hz)));
  }
};

SyntheticSequence::SyntheticSequence(const GenerateOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
SyntheticSequence::~SyntheticSequence() = default;

std::size_t SyntheticSequence::size() const { return impl_->frames; }
const calibration::StereoRig& SyntheticSequence::rig() const { return impl_->rig; }
const datasets::TargetsDescription& SyntheticSequence::targets() const { return impl_->targets; }

std::int64_t SyntheticSequence::TimestampNs(std::size_t k) const {
  return kStartNs + std::llround(static_cast<double>(k) * 1e9 / impl_->options.rate_hz);
}

SyntheticSequence::Frame SyntheticSequence::Render(std::size_t k) {
  Frame frame;
  frame.t_ns = TimestampNs(k);
  const double t_s = static_cast<double>(k) / impl_->options.rate_hz;
  frame.X_BT = impl_->motion->Poses(t_s);
  const std::uint64_t noise_seed = (impl_->options.seed << 32) + k;
  if (impl_->options.exposure_s == 0) {
    for (std::size_t i = 0; i < 2; ++i) impl_->scene.targets[i] = {kTagIds[i], frame.X_BT[i]};
    frame.view = impl_->renderer->Render(impl_->scene, noise_seed);
    return frame;
  }
  // Motion blur: scenes spread evenly over the exposure, centred on the frame time (the
  // middle one is the frame's own, so the ground truth is at the frame time).
  constexpr std::size_t kExposureSamples = 5;
  std::vector<robot_sim::Scene> exposure(kExposureSamples, impl_->scene);
  for (std::size_t j = 0; j < kExposureSamples; ++j) {
    const double offset = (static_cast<double>(j) / (kExposureSamples - 1) - 0.5) * impl_->options.exposure_s;
    const std::array<Eigen::Isometry3d, 2> X_BT = impl_->motion->Poses(t_s + offset);
    for (std::size_t i = 0; i < 2; ++i) exposure[j].targets[i] = {kTagIds[i], X_BT[i]};
  }
  frame.view = impl_->renderer->Render(exposure, impl_->rig.X_BC0, noise_seed);
  return frame;
}

GenerateReport GenerateDataset(const GenerateOptions& options,
                               const std::function<void(std::size_t, std::size_t)>& progress) {
  const WallClock::time_point start = WallClock::now();
  const std::clock_t cpu_start = std::clock();
  if (options.out.empty()) throw std::invalid_argument("--out: '' is required");
  SyntheticSequence sequence(options);
  datasets::EurocWriter writer(options.out, sequence.rig(), sequence.targets());
  GenerateReport report;
  for (std::size_t k = 0; k < sequence.size(); ++k) {
    // Between frames: what is written so far is whole frames, a dataset that reads back.
    if (StopRequested()) {
      report.stopped_by_signal = true;
      break;
    }
    const WallClock::time_point render_start = WallClock::now();
    const SyntheticSequence::Frame frame = sequence.Render(k);
    const WallClock::time_point write_start = WallClock::now();
    writer.Write(frame.t_ns, frame.view.left.image, frame.view.right.image);
    for (std::size_t i = 0; i < 2; ++i) {
      writer.WriteTruth({frame.t_ns, kTagIds[i], frame.X_BT[i].translation()});
    }
    for (std::size_t i = 0; i < 2; ++i) {
      for (int camera = 0; camera < 2; ++camera) {
        const robot_sim::TargetView& seen = (camera == 0 ? frame.view.left : frame.view.right).targets[i];
        writer.WriteCorners({frame.t_ns, seen.id, camera, seen.visibility,
                             seen.visible_fraction, seen.corners_px});
      }
    }
    const WallClock::time_point write_end = WallClock::now();
    report.render_seconds += Seconds(write_start - render_start);
    report.write_seconds += Seconds(write_end - write_start);
    report.frames = k + 1;
    if (progress) progress(k + 1, sequence.size());
  }
  writer.Close();
  report.seconds = Seconds(WallClock::now() - start);
  report.cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  return report;
}

}  // namespace pointguard::app
