#include "csv.h"

#include <charconv>
#include <cmath>
#include <limits>

namespace pointguard::datasets::internal {

namespace {

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

}  // namespace

CsvReader::CsvReader(const std::filesystem::path& path) : path_(path), in_(path) {
  if (!in_) throw std::runtime_error(path.string() + ": cannot open");
}

bool CsvReader::Next() {
  while (std::getline(in_, text_)) {
    ++line_;
    std::string_view line = text_;
    // A UTF-8 byte-order mark, as some editors write it (YAML readers skip it too).
    if (line_ == 1 && line.starts_with("\xEF\xBB\xBF")) line.remove_prefix(3);
    line = Trim(line);
    if (line.empty() || line.front() == '#') continue;
    fields_.clear();
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      fields_.push_back(Trim(line.substr(start, comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
    return true;
  }
  return false;
}

void CsvReader::ExpectFields(std::size_t count, std::string_view columns) const {
  if (fields_.size() != count) {
    throw Error(std::to_string(fields_.size()) + " fields, expected " + std::to_string(count) +
                " (" + std::string(columns) + ")");
  }
}

std::int64_t CsvReader::Int64(std::size_t i, std::string_view column) const {
  const std::string_view s = fields_[i];
  std::int64_t value = 0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (error != std::errc() || end != s.data() + s.size()) {
    throw Error(std::string(column) + ": '" + std::string(s) + "' is not an integer");
  }
  return value;
}

int CsvReader::Int(std::size_t i, std::string_view column) const {
  const std::int64_t value = Int64(i, column);
  if (value < std::numeric_limits<int>::min() || value > std::numeric_limits<int>::max()) {
    throw Error(std::string(column) + ": " + std::to_string(value) + " is out of range");
  }
  return static_cast<int>(value);
}

double CsvReader::Double(std::size_t i, std::string_view column) const {
  const std::string_view s = fields_[i];
  double value = 0;
  const auto [end, error] = std::from_chars(s.data(), s.data() + s.size(), value);
  if (error != std::errc() || end != s.data() + s.size() || !std::isfinite(value)) {
    throw Error(std::string(column) + ": '" + std::string(s) + "' is not a finite number");
  }
  return value;
}

std::runtime_error CsvReader::Error(const std::string& what) const {
  return std::runtime_error(path_.string() + ":" + std::to_string(line_) + ": " + what);
}

std::string FormatDouble(double value) {
  char buffer[32];
  const auto [end, error] = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, error == std::errc() ? end : buffer);
}

}  // namespace pointguard::datasets::internal
