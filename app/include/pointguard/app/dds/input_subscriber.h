#pragma once
// Receives Targets and Commands for a controller, through the gate.
//
// A receive thread takes what arrives on rt/pointguard/targets and rt/pointguard/command,
// decodes it, passes it through a TargetGate and pushes only what was accepted into SPSC
// queues that the control thread pops without blocking or allocating. A Targets message
// whose targets were all rejected is not forwarded. Counters say what was rejected and why.
#include <atomic>
#include <cstdint>
#include <mutex>
#include <thread>

#include "pointguard/app/dds/domain.h"
#include "pointguard/app/dds/endpoints.h"
#include "pointguard/app/dds/samples.h"
#include "pointguard/app/dds/target_gate.h"
#include "pointguard/app/runtime/spsc_queue.h"

namespace pointguard::app::dds {

struct InputSubscriberStats {
  GateCounters targets;             // per received target
  GateCounters commands;            // per received command
  std::uint64_t targets_messages = 0;   // Targets messages received
  std::uint64_t malformed = 0;      // messages that did not decode
  std::uint64_t dropped = 0;        // accepted but the control thread's queue was full
};

class InputSubscriber {
 public:
  // Creates the readers and starts the receive thread. Throws std::runtime_error on a DDS
  // error, std::invalid_argument on a bad gate configuration.
  InputSubscriber(const Participant& participant, TargetGateConfig gate, std::size_t queue_capacity = 16);
  ~InputSubscriber();
  InputSubscriber(const InputSubscriber&) = delete;
  InputSubscriber& operator=(const InputSubscriber&) = delete;

  // The control thread: the oldest accepted message, or false. Never blocks or allocates.
  bool TryPopTargets(TargetsSample* out) noexcept { return targets_queue_.TryPop(out); }
  bool TryPopCommand(CommandSample* out) noexcept { return command_queue_.TryPop(out); }

  // Any thread but the control thread (takes a lock).
  InputSubscriberStats stats() const;
  std::uint32_t MatchedTargetWriters() const { return targets_reader_.MatchedWriters(); }

 private:
  void Run();

  Reader<TargetsSample> targets_reader_;
  Reader<CommandSample> command_reader_;
  TargetGate gate_;
  SpscQueue<TargetsSample> targets_queue_;
  SpscQueue<CommandSample> command_queue_;
  dds_entity_t waitset_ = 0;
  mutable std::mutex stats_mutex_;
  InputSubscriberStats stats_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace pointguard::app::dds
