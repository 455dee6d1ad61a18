// A URDF robot's SRDF (the robot file's `srdf:`): disable_collisions and group_states, read
// with tinyxml2.
#include <exception>

#include "fuzz_support.h"
#include "pointguard/robot_model/srdf.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = pointguard::fuzz::ScratchDir() / "robot.srdf";
  pointguard::fuzz::WriteFile(path, pointguard::fuzz::Text(data, size));
  try {
    (void)pointguard::robot_model::ReadSrdf(path);
  } catch (const std::exception&) {
  }
  return 0;
}
