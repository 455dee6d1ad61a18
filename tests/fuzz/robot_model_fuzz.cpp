// `--model ROBOT.yaml`: the native robot model file (joints, segments, pairs, parameters),
// parsed and built into the RobotModel the controller uses.
#include <exception>

#include "fuzz_support.h"
#include "pointguard/robot_sim/robot_model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)pointguard::robot_sim::ParseRobotModel(pointguard::fuzz::Text(data, size), "fuzz.yaml");
  } catch (const std::exception&) {
  }
  return 0;
}
