#pragma once
// Reads a log.csv back by column name (plots, replay comparison, tests).
//
// Cells are kept as the exact text in the file, so comparing two tables compares the
// written values bit for bit; numeric accessors parse on demand with std::from_chars
// (round-trip exact with the writer's std::to_chars).
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pointguard::app {

// Invariant: every row has exactly columns().size() cells. Cells view the file's text (kept
// here) or, for quoted cells with escapes, an unescaped copy: no string per cell, which was
// most of `pointguard plot`'s time on a 60 s log. Move-only, as the views point into it.
class LogTable {
 public:
  LogTable(LogTable&&) = default;
  LogTable& operator=(LogTable&&) = default;
  LogTable(const LogTable&) = delete;
  LogTable& operator=(const LogTable&) = delete;
  // Parses `text` (see ParseCsvLog) and keeps it: the cells view it.
  static LogTable FromText(std::vector<char> text, std::string source);

  const std::string& source() const { return source_; }  // file name, for messages
  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rows() const { return columns_.empty() ? 0 : cells_.size() / columns_.size(); }
  bool HasColumn(std::string_view name) const { return Find(name).has_value(); }
  std::optional<std::size_t> Find(std::string_view name) const;
  // Throws std::runtime_error "<file>: no column 'x' (columns: a, b, ...)".
  std::size_t Index(std::string_view name) const;

  std::string_view Cell(std::size_t row, std::size_t column) const {
    return cells_[row * columns_.size() + column];
  }
  // The column as doubles; an empty cell is NaN. Throws std::runtime_error naming the file,
  // line and column of a cell that is not a number.
  std::vector<double> Doubles(std::string_view name) const;
  std::vector<std::int64_t> Int64s(std::string_view name) const;  // empty cells throw
  std::vector<std::string> Texts(std::string_view name) const;

 private:
  LogTable() = default;

  std::string source_;
  std::vector<std::string> columns_;
  std::vector<char> text_;              // the file; a vector, so a move keeps the views valid
  std::deque<std::string> unescaped_;   // quoted cells with escapes; a deque never moves them
  std::vector<std::string_view> cells_;  // row-major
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
