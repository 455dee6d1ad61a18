#pragma once
// The comma-separated files of the EuRoC layout: '#' header lines, LF or CRLF line ends,
// fields without quoting. Every error names the file and the 1-based line.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace pointguard::datasets::internal {

class CsvReader {
 public:
  // Throws when the file cannot be opened.
  explicit CsvReader(const std::filesystem::path& path);

  // Splits the next data line (skipping blank and '#' lines) into fields; false at the end.
  bool Next();
  int line() const { return line_; }
  std::size_t fields() const { return fields_.size(); }
  // Throws unless the line has exactly `count` fields.
  void ExpectFields(std::size_t count, std::string_view columns) const;

  std::string_view Field(std::size_t i) const { return fields_[i]; }
  std::int64_t Int64(std::size_t i, std::string_view column) const;
  int Int(std::size_t i, std::string_view column) const;
  double Double(std::size_t i, std::string_view column) const;  // finite

  // `<file>:<line>: <what>`.
  std::runtime_error Error(const std::string& what) const;

 private:
  std::filesystem::path path_;
  std::ifstream in_;
  std::string text_;
  std::vector<std::string_view> fields_;
  int line_ = 0;
};

// Shortest decimal text that reads back to the same double.
std::string FormatDouble(double value);

}  // namespace pointguard::datasets::internal
