#include "pointguard/app/pipeline/perception_stage.h"

#include <chrono>
#include "pointguard/app/hands.h"

namespace pointguard::app {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

class FixedPerception final : public PerceptionStage {
 public:
  FixedPerception(const calibration::StereoRig& rig, const datasets::TargetsDescription& targets,
                  const perception::TargetPerceptionSettings& settings, const Eigen::Isometry3d& X_WB)
      : PerceptionStage(rig, targets), perception_(rig, targets, settings), X_WB_(X_WB) {}

  const PerceptionResult& Process(const datasets::StereoFrame& frame, const Eigen::Isometry3d&) override {
    const auto start = std::chrono::steady_clock::now();
    const perception::PerceptionFrame& out = perception_.Process(frame);
    result_.capture_ns = frame.t_ns;
    result_.index = frame.index;
    result_.detection = out.detection;
    result_.targets = out.targets;
    result_.X_WC0 = X_WB_ * rig_.X_BC0;
    FillHandoff(perception_.tracker().tracks(), X_WB_);
    result_.processing_s = SecondsSince(start);
    return result_;
  }

 private:
  perception::TargetPerception perception_;
  Eigen::Isometry3d X_WB_;
};

class HeadPerception final : public PerceptionStage {
 public:
  HeadPerception(const calibration::StereoRig& rig, const datasets::TargetsDescription& targets,
                 const perception::TargetPerceptionSettings& settings)
      : PerceptionStage(InCameraFrame(rig), targets),
        detector_(rig_, targets, settings.detection),
        tracker_(targets, settings.tracking) {}

  const PerceptionResult& Process(const datasets::StereoFrame& frame, const Eigen::Isometry3d& X_WC0) override {
    const auto start = std::chrono::steady_clock::now();
    result_.detection = detector_.Detect(frame);
    sightings_W_ = result_.detection.sightings;
    const Eigen::Matrix3d R_WC0 = X_WC0.linear();
    for (perception::TagSighting& s : sightings_W_) {
      if (s.status != perception::SightingStatus::kTriangulated) continue;
      s.X_BT = X_WC0 * s.X_BT;
      s.p_BT = s.X_BT.translation();
      s.covariance_p_BT = R_WC0 * s.covariance_p_BT * R_WC0.transpose();
    }
    tracker_.Update(frame.t_ns, sightings_W_);
    result_.targets.resize(tracker_.size());
    tracker_.Predict(frame.t_ns, result_.targets);
    result_.capture_ns = frame.t_ns;
    result_.index = frame.index;
    result_.X_WC0 = X_WC0;
    FillHandoff(tracker_.tracks(), Eigen::Isometry3d::Identity());
    result_.processing_s = SecondsSince(start);
    return result_;
  }

 private:
  // The rig with B = C0: the detector then triangulates in the left camera's frame.
  static calibration::StereoRig InCameraFrame(calibration::StereoRig rig) {
    const Eigen::Isometry3d X_C0C1 = rig.X_C0C1();
    rig.X_BC0 = Eigen::Isometry3d::Identity();
    rig.X_BC1 = X_C0C1;
    return rig;
  }

  perception::StereoTagDetector detector_;
  perception::Tracker tracker_;
  std::vector<perception::TagSighting> sightings_W_;
};

}  // namespace

void PerceptionStage::FillHandoff(const std::vector<perception::TargetTrack>& tracks, const Eigen::Isometry3d& X_WF) {
  TargetHandoff& h = result_.handoff;
  h = TargetHandoff{};
  h.capture_ns = result_.capture_ns;
  h.frame_index = static_cast<std::int64_t>(result_.index);
  h.X_WF = X_WF;
  for (const perception::TargetTrack& track : tracks) {
    const std::size_t hand = HandIndex(track.hand);
    if (h.has_track[hand]) continue;  // the first target of each hand drives it
    h.has_track[hand] = true;
    h.tracks[hand] = track;
  }
}

std::unique_ptr<PerceptionStage> PerceptionStage::Fixed(const calibration::StereoRig& rig,
                                                        const datasets::TargetsDescription& targets,
                                                        const perception::TargetPerceptionSettings& settings,
                                                        const Eigen::Isometry3d& X_WB) {
  return std::make_unique<FixedPerception>(rig, targets, settings, X_WB);
}

std::unique_ptr<PerceptionStage> PerceptionStage::Head(const calibration::StereoRig& rig,
                                                       const datasets::TargetsDescription& targets,
                                                       const perception::TargetPerceptionSettings& settings) {
  return std::make_unique<HeadPerception>(rig, targets, settings);
}

}  // namespace pointguard::app
