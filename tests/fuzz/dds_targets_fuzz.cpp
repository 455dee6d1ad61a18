// rt/pointguard/targets (pointguard_msgs/Targets) as control-node receives it, then its gate.
#include "dds_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pointguard::app::dds;
  static TargetGate gate(TargetGateConfig{.targets = {{0, Hand::kRight}, {1, Hand::kLeft}}});
  static TargetGate any_id{TargetGateConfig{}};
  pointguard::fuzz::ReceiveCdr<TargetsSample>(data, size, nullptr, [](TargetsSample sample) {
    TargetsSample copy = sample;
    gate.Filter(&sample, sample.stamp_ns);
    any_id.Filter(&copy, copy.stamp_ns + 1'000'000);
  });
  return 0;
}
