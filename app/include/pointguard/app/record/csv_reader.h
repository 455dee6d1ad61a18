#pragma once
// Reads a log.csv back by column name (plots, replay comparison, tests).
//
// Cells are kept as the exact text in the file, so comparing two tables compares the
// written values bit for bit; numeric accessors parse on demand with std::from_chars
// (round-trip exact with the writer's std::to_chars).
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pointguard::app {

// Invariant: every row has exactly columns().size() cells.
class LogTable {
 public:
  LogTable(std::string source, std::vector<std::string> columns,
           std::vector<std::string> cells);

  const std::string& source() const { return source_; }  // file name, for messages
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return columns_.empty() ? 0 : cells_.size() / columns_.size(); }
  bool HasColumn(std::string_view name) const { return Find(name).has_value(); }
  std::optional<std::size_t> Find(std::string_view name) const;
  // Throws std::runtime_error "<file>: no column 'x' (columns: a, b, ...)".
  std::size_t Index(std::string_view name) const;

  const std::string& Cell(std::size_t row, std::size_t column) const {
    return cells_[row * columns_.size() + column];
  }
  // The column as doubles; an empty cell is NaN. Throws std::runtime_error naming the file,
  // line and column of a cell that is not a number.
  std::vector<double> Doubles(std::string_view name) const;
  std::vector<std::int64_t> Int64s(std::string_view name) const;  // empty cells throw
  std::vector<std::string> Texts(std::string_view name) const;

 private:
  std::string source_;
  std::vector<std::string> columns_;
  std::vector<std::string> cells_;  // row-major
};

// Parses RFC 4180 CSV with a header line (quoted fields, doubled quotes, CRLF or LF).
// Throws std::runtime_error naming the file and line for unreadable files, a missing header,
// duplicate column names and rows with the wrong number of fields.
LogTable ReadCsvLog(const std::string& path);
LogTable ParseCsvLog(std::string_view text, std::string source);

// Parses a whole cell as a double or int64 (exact inverses of the writer's formatting).
std::optional<double> ParseExactDouble(std::string_view text);
std::optional<std::int64_t> ParseInt64(std::string_view text);

}  // namespace pointguard::app
