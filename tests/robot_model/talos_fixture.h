#pragma once
// TALOS from the repository (robot_sim/robots/talos), imported once per test binary.
#include <filesystem>
#include <string>

#include "pointguard/robot_model/import.h"

namespace pointguard::robot_model::testing {

inline std::filesystem::path TalosDir() {
  return std::filesystem::path(POINTGUARD_SOURCE_DIR) / "robot_sim" / "robots" / "talos";
}
inline std::filesystem::path TalosFile() { return TalosDir() / "talos.yaml"; }
inline std::filesystem::path TalosUrdf() {
  return TalosDir() / "example-robot-data" / "robots" / "talos_data" / "robots" / "talos_reduced.urdf";
}
inline std::filesystem::path TalosSrdf() {
  return TalosDir() / "example-robot-data" / "robots" / "talos_data" / "srdf" / "talos.srdf";
}

inline const ImportedRobot& Talos() {
  static const ImportedRobot robot = ImportRobot(TalosFile());
  return robot;
}

}  // namespace pointguard::robot_model::testing
