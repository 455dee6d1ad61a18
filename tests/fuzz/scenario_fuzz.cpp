// `pointguard scenario FILE`: a scenario file against the humanoid model.
#include <exception>

#include "fuzz_support.h"
#include "pointguard/robot_sim/robot_model_file.h"
#include "pointguard/robot_sim/scenario_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const pointguard::control::RobotModel model = pointguard::robot_sim::LoadRobotModel(
      std::filesystem::path(POINTGUARD_SOURCE_DIR) / "robot_sim" / "models" / "humanoid.yaml");
  try {
    (void)pointguard::robot_sim::ParseScenario(pointguard::fuzz::Text(data, size), "fuzz.yaml", model);
  } catch (const std::exception&) {
  }
  return 0;
}
