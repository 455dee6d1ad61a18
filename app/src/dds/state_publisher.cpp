#include "pointguard/app/dds/state_publisher.h"

#include <chrono>

#include "pointguard/app/dds/topics.h"

namespace pointguard::app::dds {

StatePublisher::StatePublisher(const Participant& participant, StatePublisherConfig config)
    : joint_state_queue_(config.queue_capacity),
      collision_queue_(config.queue_capacity),
      targets_queue_(config.queue_capacity),
      poll_period_ns_(config.poll_period_ns) {
  if (config.publish_robot_state) {
    joint_states_.emplace(participant, kJointStatesTopic, std::move(config.joint_names));
    collision_.emplace(participant, kCollisionTopic, std::move(config.segment_names));
  }
  if (config.publish_targets) {
    targets_.emplace(participant, kTargetsTopic);
    target_right_.emplace(participant, kTargetRightTopic);
    target_left_.emplace(participant, kTargetLeftTopic);
  }
  thread_ = std::thread([this] { Run(); });
}

std::uint32_t StatePublisher::MatchedJointStateReaders() const {
  return joint_states_ ? joint_states_->MatchedReaders() : 0;
}

std::uint32_t StatePublisher::MatchedTargetsReaders() const {
  return targets_ ? targets_->MatchedReaders() : 0;
}

StatePublisher::~StatePublisher() {
  stop_.store(true, std::memory_order_release);
  Wake();
  thread_.join();
}

void StatePublisher::Wake() noexcept {
  wake_.fetch_add(1, std::memory_order_release);
  wake_.notify_one();  // a futex wake only when the thread sleeps
}

bool StatePublisher::PushJointState(const JointStateSample& sample) noexcept {
  if (!joint_states_) return false;
  if (!joint_state_queue_.TryPush(sample)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  pushed_.fetch_add(1, std::memory_order_relaxed);
  if (poll_period_ns_ <= 0) Wake();
  return true;
}

bool StatePublisher::PushCollisionStatus(const CollisionStatusSample& sample) noexcept {
  if (!collision_) return false;
  if (!collision_queue_.TryPush(sample)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  pushed_.fetch_add(1, std::memory_order_relaxed);
  if (poll_period_ns_ <= 0) Wake();
  return true;
}

bool StatePublisher::PushTargets(const TargetsSample& sample) noexcept {
  if (!targets_) return false;
  if (!targets_queue_.TryPush(sample)) {
    dropped_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  pushed_.fetch_add(1, std::memory_order_relaxed);
  if (poll_period_ns_ <= 0) Wake();
  return true;
}

std::size_t StatePublisher::Drain() {
  std::size_t drained = 0;
  auto count = [this](bool ok, std::atomic<std::uint64_t>* written) {
    (ok ? *written : write_errors_).fetch_add(1, std::memory_order_relaxed);
  };
  while (const JointStateSample* sample = joint_state_queue_.Front()) {
    count(joint_states_->Write(*sample), &joint_states_written_);
    joint_state_queue_.Pop();
    ++drained;
  }
  while (const CollisionStatusSample* sample = collision_queue_.Front()) {
    count(collision_->Write(*sample), &collision_written_);
    collision_queue_.Pop();
    ++drained;
  }
  while (const TargetsSample* sample = targets_queue_.Front()) {
    count(targets_->Write(*sample), &targets_written_);
    for (const Hand hand : {Hand::kRight, Hand::kLeft}) {
      for (std::uint32_t i = 0; i < sample->count && i < TargetsSample::kCapacity; ++i) {
        const TargetSample& target = sample->targets[i];
        if (target.hand != hand) continue;
        Writer<PointStampedSample>& writer = hand == Hand::kRight ? *target_right_ : *target_left_;
        count(writer.Write({target.stamp_ns, target.p_BT}), &points_written_);
        break;
      }
    }
    targets_queue_.Pop();
    ++drained;
  }
  return drained;
}

void StatePublisher::Run() {
  for (;;) {
    const std::uint32_t seen = wake_.load(std::memory_order_acquire);
    const bool stopping = stop_.load(std::memory_order_acquire);
    drained_.fetch_add(Drain(), std::memory_order_release);
    if (stopping) return;
    if (poll_period_ns_ > 0) {
      std::this_thread::sleep_for(std::chrono::nanoseconds(poll_period_ns_));
    } else {
      wake_.wait(seen, std::memory_order_acquire);  // returns at once if a push came meanwhile
    }
  }
}

bool StatePublisher::Flush(std::int64_t timeout_ns) const {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::nanoseconds(timeout_ns);
  const std::uint64_t target = pushed_.load(std::memory_order_acquire);
  while (drained_.load(std::memory_order_acquire) < target) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

StatePublisherStats StatePublisher::stats() const {
  StatePublisherStats stats;
  stats.joint_states_written = joint_states_written_.load(std::memory_order_relaxed);
  stats.collision_written = collision_written_.load(std::memory_order_relaxed);
  stats.targets_written = targets_written_.load(std::memory_order_relaxed);
  stats.points_written = points_written_.load(std::memory_order_relaxed);
  stats.dropped = dropped_.load(std::memory_order_relaxed);
  stats.write_errors = write_errors_.load(std::memory_order_relaxed);
  return stats;
}

}  // namespace pointguard::app::dds
