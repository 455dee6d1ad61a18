#pragma once
// `pointguard model check`: loads a robot file (URDF import) or a native model YAML, writes
// DIR/model.json (sizes, fits, the collision matrix, the rest clearance, whether the
// controller drives it) and DIR/model.png (front and side views of the capsules over the
// mesh silhouettes). docs/robot-model.md describes every field.

#include <filesystem>

#include <nlohmann/json.hpp>

namespace pointguard::app {

struct ModelCheckOptions {
  std::filesystem::path model;
  std::filesystem::path out;
  bool image = true;
};

// Returns model.json's content; throws (file, field, value) on a bad model.
nlohmann::json RunModelCheck(const ModelCheckOptions& options);

}  // namespace pointguard::app
