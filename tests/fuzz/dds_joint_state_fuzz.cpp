// rt/joint_states (sensor_msgs/JointState) as `monitor` and the tests' readers receive it;
// the joint names are kept across samples as Reader<JointStateSample> keeps them.
#include "dds_fuzz.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace pointguard::app::dds;
  static std::vector<std::string> names;
  pointguard::fuzz::ReceiveCdr<JointStateSample>(data, size, &names, [](const JointStateSample& sample) {
    double sum = 0;
    for (std::uint32_t i = 0; i < sample.joint_count; ++i) sum += sample.position[i] + sample.velocity[i];
    (void)sum;
  });
  return 0;
}
