#pragma once
// Publishes the robot's state without ever making the control thread wait for DDS.
//
// The control thread (and the perception thread, for targets) copies each sample into a
// lock-free SPSC queue, sized at construction: a push allocates nothing, never blocks and,
// when the queue is full, drops the sample and counts it. The publisher's own thread
// drains the queues and writes to DDS, either polling (the default: a push is then a few
// memory operations, no system call) or woken by every push (a futex wake in the pushing
// thread, for the lowest latency):
//
//   PushJointState       -> rt/joint_states          (every control tick, 200 Hz)
//   PushCollisionStatus  -> rt/pointguard/collision  (every control tick)
//   PushTargets          -> rt/pointguard/targets, and per hand the first target of that
//                           hand -> rt/pointguard/target_right|left (perception rate)
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/samples.h"
#include "pointguard/app/runtime/spsc_queue.h"

namespace pointguard::app::dds {

struct StatePublisherConfig {
  std::vector<std::string> joint_names;    // the model's joints, in q order
  std::vector<std::string> segment_names;  // what CollisionPairSample indexes
  std::size_t queue_capacity = 64;         // samples per stream: 320 ms of control ticks
  // [ns] between the publisher thread's polls; 0 wakes it on every push instead.
  std::int64_t poll_period_ns = 1'000'000;
  // Which topics this process owns: a control process publishes the robot state, a
  // perception process the targets. A Push* of a stream that is off returns false.
  bool publish_robot_state = true;  // rt/joint_states, rt/pointguard/collision
  bool publish_targets = true;      // rt/pointguard/targets, rt/pointguard/target_right|left
};

struct StatePublisherStats {
  std::uint64_t joint_states_written = 0;
  std::uint64_t collision_written = 0;
  std::uint64_t targets_written = 0;
  std::uint64_t points_written = 0;  // PointStamped, both hands
  std::uint64_t dropped = 0;         // pushes refused because a queue was full
  std::uint64_t write_errors = 0;    // samples DDS or the encoder refused
};

class StatePublisher {
 public:
  // Creates the writers and starts the publisher thread. Throws std::runtime_error on a
  // DDS error or more joints than JointStateSample::kCapacity.
  StatePublisher(const Participant& participant, StatePublisherConfig config);
  // Writes what is still queued, then stops the thread.
  ~StatePublisher();
  StatePublisher(const StatePublisher&) = delete;
  StatePublisher& operator=(const StatePublisher&) = delete;

  // One producer thread each (the control thread for the first two, the perception
  // thread for targets). Never block, never allocate; false when the sample was dropped.
  bool PushJointState(const JointStateSample& sample) noexcept;
  bool PushCollisionStatus(const CollisionStatusSample& sample) noexcept;
  bool PushTargets(const TargetsSample& sample) noexcept;

  // Waits at most `timeout_ns` until everything pushed so far has been written.
  bool Flush(std::int64_t timeout_ns) const;

  StatePublisherStats stats() const;
  // Readers matched on rt/joint_states and rt/pointguard/targets (for waiting on discovery).
  std::uint32_t MatchedJointStateReaders() const;
  std::uint32_t MatchedTargetsReaders() const;

 private:
  void Wake() noexcept;
  void Run();
  std::size_t Drain();

  std::optional<Writer<JointStateSample>> joint_states_;
  std::optional<Writer<CollisionStatusSample>> collision_;
  std::optional<Writer<TargetsSample>> targets_;
  std::optional<Writer<PointStampedSample>> target_right_;
  std::optional<Writer<PointStampedSample>> target_left_;

  SpscQueue<JointStateSample> joint_state_queue_;
  SpscQueue<CollisionStatusSample> collision_queue_;
  SpscQueue<TargetsSample> targets_queue_;
  const std::int64_t poll_period_ns_;

  std::atomic<std::uint32_t> wake_{0};  // bumped to wake the thread when it does not poll
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> pushed_{0};
  std::atomic<std::uint64_t> drained_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<std::uint64_t> joint_states_written_{0};
  std::atomic<std::uint64_t> collision_written_{0};
  std::atomic<std::uint64_t> targets_written_{0};
  std::atomic<std::uint64_t> points_written_{0};
  std::atomic<std::uint64_t> write_errors_{0};
  std::thread thread_;
};

}  // namespace pointguard::app::dds
