#pragma once
// Checked access to the YAML files of calibration/ (sensor.yaml, camera_info, board files):
// every error names the file, the field and the offending value.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace pointguard::calibration {

// Shortest text that reads back to the same double ("0.1", "458.654", "1e-05").
std::string FormatDouble(double value);
// A string as a YAML scalar, quoted when it needs to be.
std::string YamlScalar(const std::string& value);
// Writes text to path, creating the parent directories; throws naming the file.
void WriteTextFile(const std::filesystem::path& path, const std::string& text);

class YamlFile {
 public:
  // Parses path; accepts OpenCV's `%YAML:1.0` first line. Throws when the file cannot be
  // read or parsed, or when its top level is not a map.
  explicit YamlFile(const std::filesystem::path& path);

  const YAML::Node& root() const { return root_; }
  const std::filesystem::path& path() const { return path_; }

  // `<file>: <field>: <what>`.
  std::runtime_error Error(const std::string& field, const std::string& what) const;

  // `field` is the full name for messages ("T_BS.rows"); the key looked up in `node` is
  // its last dotted component.
  YAML::Node Required(const YAML::Node& node, const std::string& field) const;
  std::string String(const YAML::Node& node, const std::string& field) const;
  double Double(const YAML::Node& node, const std::string& field) const;  // finite
  int Int(const YAML::Node& node, const std::string& field) const;
  // A sequence of exactly `count` finite numbers.
  std::vector<double> Doubles(const YAML::Node& node, const std::string& field,
                              std::size_t count) const;
  // A {rows, cols, data} map (EuRoC T_BS, ROS camera_info matrices) of exactly rows x cols
  // finite numbers, row-major. cols < 0 accepts any column count and stores it there.
  std::vector<double> Matrix(const YAML::Node& node, const std::string& field, int rows,
                             int* cols) const;

 private:
  double ToDouble(const YAML::Node& value, const std::string& field) const;

  std::filesystem::path path_;
  YAML::Node root_;
};

}  // namespace pointguard::calibration
