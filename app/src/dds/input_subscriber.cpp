#include "pointguard/app/dds/input_subscriber.h"

#include <stdexcept>
#include <vector>

#include "pointguard/app/dds/topics.h"

namespace pointguard::app::dds {

InputSubscriber::InputSubscriber(const Participant& participant, TargetGateConfig gate,
                                 std::size_t queue_capacity)
    : targets_reader_(participant, kTargetsTopic),
      command_reader_(participant, kCommandTopic),
      gate_(std::move(gate)),
      targets_queue_(queue_capacity),
      command_queue_(queue_capacity) {
  waitset_ = dds_create_waitset(participant.handle());
  if (waitset_ < 0 || dds_waitset_attach(waitset_, targets_reader_.handle(), 0) < 0 ||
      dds_waitset_attach(waitset_, command_reader_.handle(), 1) < 0) {
    if (waitset_ > 0) dds_delete(waitset_);
    throw std::runtime_error("DDS waitset for the input subscriber: " +
                             std::string(dds_strretcode(waitset_)));
  }
  thread_ = std::thread([this] { Run(); });
}

InputSubscriber::~InputSubscriber() {
  stop_.store(true, std::memory_order_release);
  dds_waitset_set_trigger(waitset_, true);
  thread_.join();
  dds_delete(waitset_);
}

void InputSubscriber::Run() {
  std::vector<TargetsSample> targets;
  std::vector<CommandSample> commands;
  targets.reserve(32);
  commands.reserve(32);
  while (!stop_.load(std::memory_order_acquire)) {
    dds_waitset_wait(waitset_, nullptr, 0, DDS_MSECS(100));
    targets.clear();
    commands.clear();
    targets_reader_.Take(&targets);
    command_reader_.Take(&commands);
    const std::int64_t now_ns = WallClockNs();
    std::uint64_t dropped = 0;
    for (TargetsSample& sample : targets) {
      if (gate_.Filter(&sample, now_ns) > 0 && !targets_queue_.TryPush(sample)) ++dropped;
    }
    for (const CommandSample& command : commands) {
      if (gate_.Admit(command, now_ns) && !command_queue_.TryPush(command)) ++dropped;
    }
    const std::lock_guard lock(stats_mutex_);
    stats_.targets = gate_.target_counters();
    stats_.commands = gate_.command_counters();
    stats_.targets_messages += targets.size();
    stats_.malformed = targets_reader_.malformed() + command_reader_.malformed();
    stats_.dropped += dropped;
  }
}

InputSubscriberStats InputSubscriber::stats() const {
  const std::lock_guard lock(stats_mutex_);
  return stats_;
}

}  // namespace pointguard::app::dds
