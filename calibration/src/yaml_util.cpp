#include "yaml_util.h"

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "pointguard/calibration/yaml_merge_keys.h"

namespace pointguard::calibration {

std::string FormatDouble(double value) {
  std::array<char, 32> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string YamlScalar(const std::string& value) {
  YAML::Emitter emitter;
  emitter << value;
  return emitter.c_str();
}

void WriteTextFile(const std::filesystem::path& path, const std::string& text) {
  if (path.has_parent_path()) {
    std::error_code error;
    std::filesystem::create_directories(path.parent_path(), error);
    if (error) {
      throw std::runtime_error(path.parent_path().string() +
                               ": cannot create directory: " + error.message());
    }
  }
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) throw std::runtime_error(path.string() + ": cannot write");
}

YamlFile::YamlFile(const std::filesystem::path& path) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot open for reading");
  std::stringstream buffer;
  buffer << in.rdbuf();
  std::string text = buffer.str();
  // OpenCV FileStorage and EuRoC write `%YAML:1.0`, which is not a valid YAML directive.
  if (text.rfind("%YAML:", 0) == 0) {
    const std::size_t end_of_line = text.find('\n');
    text.erase(0, end_of_line == std::string::npos ? text.size() : end_of_line);
  }
  try {
    root_ = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path.string() + ": line " + std::to_string(e.mark.line + 1) +
                             ": not valid YAML: " + e.msg);
  }
  RejectYamlMergeKeys(root_, path.string());
  if (!root_.IsMap()) throw std::runtime_error(path.string() + ": expected a YAML map at the top level");
}

std::runtime_error YamlFile::Error(const std::string& field, const std::string& what) const {
  return std::runtime_error(path_.string() + ": " + field + ": " + what);
}

YAML::Node YamlFile::Required(const YAML::Node& node, const std::string& field) const {
  const std::size_t dot = field.rfind('.');
  const std::string key = dot == std::string::npos ? field : field.substr(dot + 1);
  const YAML::Node value = node[key];
  if (!value.IsDefined() || value.IsNull()) throw Error(field, "missing");
  return value;
}

std::string YamlFile::String(const YAML::Node& node, const std::string& field) const {
  const YAML::Node value = Required(node, field);
  if (!value.IsScalar()) throw Error(field, "expected a string");
  return value.Scalar();
}

double YamlFile::ToDouble(const YAML::Node& value, const std::string& field) const {
  if (!value.IsScalar()) throw Error(field, "expected a number");
  double number = 0;
  try {
    number = value.as<double>();
  } catch (const YAML::Exception&) {
    throw Error(field, "'" + value.Scalar() + "' is not a number");
  }
  if (!std::isfinite(number)) throw Error(field, "'" + value.Scalar() + "' is not finite");
  return number;
}

double YamlFile::Double(const YAML::Node& node, const std::string& field) const {
  return ToDouble(Required(node, field), field);
}

int YamlFile::Int(const YAML::Node& node, const std::string& field) const {
  const double number = Double(node, field);
  if (number != std::floor(number) || std::abs(number) > 1e9) {
    throw Error(field, FormatDouble(number) + " is not an integer");
  }
  return static_cast<int>(number);
}

std::vector<double> YamlFile::Doubles(const YAML::Node& node, const std::string& field,
                                      std::size_t count) const {
  const YAML::Node value = Required(node, field);
  if (!value.IsSequence()) throw Error(field, "expected a list of " + std::to_string(count) + " numbers");
  if (value.size() != count) {
    throw Error(field, std::to_string(value.size()) + " values, expected " + std::to_string(count));
  }
  std::vector<double> numbers;
  numbers.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    numbers.push_back(ToDouble(value[i], field + "[" + std::to_string(i) + "]"));
  }
  return numbers;
}

std::vector<double> YamlFile::Matrix(const YAML::Node& node, const std::string& field, int rows,
                                     int* cols) const {
  const YAML::Node matrix = Required(node, field);
  if (!matrix.IsMap()) throw Error(field, "expected a map {rows, cols, data}");
  const int file_rows = Int(matrix, field + ".rows");
  const int file_cols = Int(matrix, field + ".cols");
  if (file_rows != rows || (*cols >= 0 && file_cols != *cols) || file_cols < 1) {
    throw Error(field, std::to_string(file_rows) + "x" + std::to_string(file_cols) +
                           " matrix, expected " + std::to_string(rows) + "x" +
                           (*cols >= 0 ? std::to_string(*cols) : std::string("N")));
  }
  *cols = file_cols;
  return Doubles(matrix, field + ".data", static_cast<std::size_t>(rows * file_cols));
}

}  // namespace pointguard::calibration
