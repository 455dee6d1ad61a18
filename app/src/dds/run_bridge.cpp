#include "pointguard/app/dds/run_bridge.h"

#include <algorithm>
#include <cmath>

#include "pointguard/app/dds/samples.h"
#include "pointguard/app/runtime/clock.h"
#include "pointguard/app/hands.h"

namespace pointguard::app {

DdsBridge::DdsBridge(const DdsBridgeSettings& settings, const control::RobotModel& model,
                     const control::Controller& controller, const std::optional<view::CameraMount>& cameras) {
  if (!settings.enabled) return;
  const dds::DomainConfig config = dds::ResolveDomainConfig(settings.config);
  description_ = dds::Describe(config);
  participant_ = std::make_unique<dds::Participant>(settings.domain_id, config);
  dds::StatePublisherConfig pc;
  pc.joint_names = dds::JointNames(model);
  pc.segment_names = dds::SegmentNames(controller.world());
  publisher_ = std::make_unique<dds::StatePublisher>(*participant_, pc);
  visualization_ = dds::MakeVisualizationPublisher(*participant_, controller, cameras);
}

void DdsBridge::PushState(const Eigen::VectorXd& q, const Eigen::VectorXd& qdot, const control::StepResult& result,
                          const Eigen::Isometry3d& X_BW) {
  if (!publisher_) return;
  const std::int64_t stamp = dds::WallClockNs();
  dds::FillJointState(q, qdot, stamp, &joint_state_);
  publisher_->PushJointState(joint_state_);
  dds::FillCollisionStatus(result, X_BW, stamp, &collision_);
  publisher_->PushCollisionStatus(collision_);
}

void DdsBridge::PushVisualization(const control::Controller& controller, const Eigen::VectorXd& q,
                                  const std::array<std::optional<Eigen::Vector3d>, control::kNumHands>& p_W_true) {
  if (!visualization_) return;
  dds::FillVisualization(controller, q, dds::WallClockNs(), p_W_true, &visual_);
  visualization_->PushState(visual_);
}

void DdsBridge::PushTargets(std::span<const perception::TrackedTarget> targets, const Eigen::Isometry3d& X_WF,
                            const Eigen::Isometry3d& X_BW) {
  if (!publisher_) return;
  targets_.stamp_ns = dds::WallClockNs();
  targets_.count = 0;
  const Eigen::Isometry3d X_BF = X_BW * X_WF;
  for (const perception::TrackedTarget& t : targets) {
    if (targets_.count >= dds::TargetsSample::kCapacity) break;
    dds::TargetSample& out = targets_.targets[targets_.count++];
    out.id = static_cast<std::uint32_t>(t.id);
    out.hand = ToControlHand(t.hand);
    out.p_BT = X_BF * t.p_BT;
    out.v_BT = X_BF.linear() * t.v_BT;
    out.visible = t.visible;
    out.stale_age = std::isfinite(t.age_s) ? t.age_s : 1e9;
    out.stamp_ns = targets_.stamp_ns - static_cast<std::int64_t>(1e9 * std::min(out.stale_age, 1e9));
  }
  publisher_->PushTargets(targets_);
  visualization_->PushTargets(targets_);
}

nlohmann::json DdsBridge::Json() const {
  if (!publisher_) return {{"enabled", false}};
  const dds::StatePublisherStats st = publisher_->stats();
  return {{"enabled", true}, {"network", description_}, {"joint_states_written", st.joint_states_written},
          {"collision_written", st.collision_written}, {"targets_written", st.targets_written},
          {"dropped", st.dropped}, {"write_errors", st.write_errors},
          {"tf_written", visualization_->stats().tf_written}, {"markers_written", visualization_->stats().markers_written}};
}

void DdsBridge::Close() {
  if (publisher_) publisher_->Flush(200 * kNsPerMillisecond);
  visualization_.reset();
  publisher_.reset();
  participant_.reset();
}

}  // namespace pointguard::app
