#include "pointguard/app/record/csv_reader.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

namespace pointguard::app {

LogTable::LogTable(std::string source, std::vector<std::string> columns,
                   std::vector<std::string> cells)
    : source_(std::move(source)), columns_(std::move(columns)), cells_(std::move(cells)) {}

std::optional<std::size_t> LogTable::Find(std::string_view name) const {
  const auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end()) return std::nullopt;
  return static_cast<std::size_t>(it - columns_.begin());
}

std::size_t LogTable::Index(std::string_view name) const {
  if (const auto index = Find(name)) return *index;
  std::string known;
  for (const auto& column : columns_) known += (known.empty() ? "" : ", ") + column;
  throw std::runtime_error(source_ + ": no column '" + std::string(name) + "' (columns: " +
                           known + ")");
}

namespace {
// Line numbers in messages are 1-based file lines: the header is line 1.
std::string Where(const std::string& source, std::size_t row, std::string_view column) {
  return source + ": line " + std::to_string(row + 2) + ", column '" + std::string(column) + "'";
}
}  // namespace

std::vector<double> LogTable::Doubles(std::string_view name) const {
  const std::size_t column = Index(name);
  std::vector<double> values(rows());
  for (std::size_t r = 0; r < values.size(); ++r) {
    const std::string& cell = Cell(r, column);
    if (cell.empty()) {
      values[r] = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    const auto value = ParseExactDouble(cell);
    if (!value) throw std::runtime_error(Where(source_, r, name) + ": '" + cell + "' is not a number");
    values[r] = *value;
  }
  return values;
}

std::vector<std::int64_t> LogTable::Int64s(std::string_view name) const {
  const std::size_t column = Index(name);
  std::vector<std::int64_t> values(rows());
  for (std::size_t r = 0; r < values.size(); ++r) {
    const auto value = ParseInt64(Cell(r, column));
    if (!value) {
      throw std::runtime_error(Where(source_, r, name) + ": '" + Cell(r, column) +
                               "' is not an integer");
    }
    values[r] = *value;
  }
  return values;
}

std::vector<std::string> LogTable::Texts(std::string_view name) const {
  const std::size_t column = Index(name);
  std::vector<std::string> values(rows());
  for (std::size_t r = 0; r < values.size(); ++r) values[r] = Cell(r, column);
  return values;
}

std::optional<double> ParseExactDouble(std::string_view text) {
  double value = 0.0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

std::optional<std::int64_t> ParseInt64(std::string_view text) {
  std::int64_t value = 0;
  const char* end = text.data() + text.size();
  const auto result = std::from_chars(text.data(), end, value);
  if (result.ec != std::errc() || result.ptr != end) return std::nullopt;
  return value;
}

LogTable ParseCsvLog(std::string_view text, std::string source) {
  std::vector<std::string> header;
  std::vector<std::string> cells;
  std::vector<std::string> fields;
  std::string field;
  std::size_t line = 1;        // current physical line, for messages
  std::size_t record_line = 1;  // line where the current record started
  bool in_quotes = false;
  bool at_record_start = true;

  const auto end_record = [&] {
    fields.push_back(std::move(field));
    field.clear();
    if (header.empty()) {
      header = std::move(fields);
      // About one cell per 12 characters of a numeric log: one allocation instead of ~20.
      cells.reserve(text.size() / 12);
      std::unordered_set<std::string_view> seen;
      for (const auto& name : header) {
        if (name.empty() || !seen.insert(name).second) {
          throw std::runtime_error(source + ": line 1: column name '" + name +
                                   "' is empty or appears twice");
        }
      }
    } else {
      if (fields.size() != header.size()) {
        throw std::runtime_error(source + ": line " + std::to_string(record_line) + ": " +
                                 std::to_string(fields.size()) + " fields, the header has " +
                                 std::to_string(header.size()));
      }
      for (auto& f : fields) cells.push_back(std::move(f));
    }
    fields.clear();
    at_record_start = true;
  };

  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (at_record_start) {
      record_line = line;
      at_record_start = false;
    }
    if (in_quotes) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          in_quotes = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    switch (c) {
      case '"':
        in_quotes = true;
        break;
      case ',':
        fields.push_back(std::move(field));
        field.clear();
        break;
      case '\r':
        break;  // CRLF line ends
      case '\n':
        end_record();
        ++line;
        break;
      default: {
        // A run of plain characters in one append: the log's cells are all plain numbers.
        std::size_t j = i + 1;
        while (j < text.size() && text[j] != ',' && text[j] != '\n' && text[j] != '\r' && text[j] != '"') ++j;
        field.append(text.data() + i, j - i);
        i = j - 1;
      }
    }
  }
  if (in_quotes) {
    throw std::runtime_error(source + ": line " + std::to_string(record_line) +
                             ": a quoted field is not closed");
  }
  if (!at_record_start) end_record();  // last line without '\n'
  if (header.empty()) throw std::runtime_error(source + ": empty file, expected a header line");
  return LogTable(std::move(source), std::move(header), std::move(cells));
}

LogTable ReadCsvLog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open for reading");
  std::ostringstream content;
  content << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": read failed");
  return ParseCsvLog(content.str(), path);
}

}  // namespace pointguard::app
