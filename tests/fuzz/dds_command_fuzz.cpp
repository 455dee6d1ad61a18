// rt/pointguard/command (pointguard_msgs/Command) as control-node receives it, then its gate.
#include "dds_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pointguard::app::dds;
  static TargetGate gate(TargetGateConfig{.targets = {{0, Hand::kRight}, {1, Hand::kLeft}}});
  pointguard::fuzz::ReceiveCdr<CommandSample>(data, size, nullptr, [](const CommandSample& command) {
    (void)gate.Admit(command, command.stamp_ns);
  });
  return 0;
}
