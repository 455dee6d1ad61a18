// `--model ROBOT.yaml` for a URDF robot: the robot file beside a URDF (hands, camera, gaze,
// locked joints, overrides), read into a RobotFile. The files it names have their own targets:
// urdf_import (the URDF under a fixed robot file), srdf, mesh (assimp and the capsule fit).
#include <exception>

#include "fuzz_support.h"
#include "pointguard/robot_model/robot_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path path = pointguard::fuzz::ScratchDir() / "robot.yaml";
  pointguard::fuzz::WriteFile(path, pointguard::fuzz::Text(data, size));
  try {
    (void)pointguard::robot_model::ReadRobotFile(path);
  } catch (const std::exception&) {
  }
  return 0;
}
