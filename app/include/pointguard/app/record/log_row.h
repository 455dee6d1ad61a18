#pragma once
// The rows of a run log (log.csv): named columns fixed at construction, one row per tick.
//
// A LogRow is filled by the control thread without allocating: cells are a tagged union of
// int64, double and short text held in place. Doubles are printed as the shortest decimal
// that parses back to the same bits (std::to_chars), so two logs are equal as text exactly
// when their values are equal bit for bit: that is what replay regression compares.
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pointguard::app {

// Column names in order. Invariant: names are unique, non-empty and free of the CSV
// special characters (comma, quote, CR, LF), so the header needs no quoting.
class LogSchema {
 public:
  // Throws std::invalid_argument naming the offending column.
  explicit LogSchema(std::vector<std::string> columns);

  std::size_t size() const { return columns_.size(); }
  const std::string& name(std::size_t column) const { return columns_[column]; }
  const std::vector<std::string>& names() const { return columns_; }
  std::optional<std::size_t> Find(std::string_view name) const;
  // The column's index; throws std::out_of_range "log schema: no column 'x'" when absent.
  std::size_t Index(std::string_view name) const;

 private:
  std::vector<std::string> columns_;
};

class LogRow {
 public:
  static constexpr std::size_t kMaxText = 47;  // longer text is cut and the row marked
  // Upper bound of the CSV text of one cell: a fully quoted text of doubled quotes.
  static constexpr std::size_t kMaxCellChars = 2 * kMaxText + 2;

  explicit LogRow(std::size_t columns);

  // Setters ignore an out-of-range column (the row is marked, see truncated()); never throw.
  void Set(std::size_t column, double value);
  void Set(std::size_t column, std::string_view text);
  void Set(std::size_t column, const char* text) { Set(column, std::string_view(text)); }
  template <std::integral Int>
  void Set(std::size_t column, Int value) { SetInt(column, static_cast<std::int64_t>(value)); }
  void SetInt(std::size_t column, std::int64_t value);

  // Empties every cell (an unset cell is written as an empty field).
  void Clear();
  std::size_t size() const { return cells_.size(); }
  // True when a text was cut to kMaxText or a column index was out of range since Clear().
  bool truncated() const { return truncated_; }

  // Writes the row as one CSV line with '\n' into `out`, which must hold MaxLineChars();
  // returns the number of chars written.
  std::size_t FormatCsv(char* out) const;
  std::size_t MaxLineChars() const { return cells_.size() * (kMaxCellChars + 1) + 1; }

 private:
  enum class Kind : std::uint8_t { kEmpty, kInt, kReal, kText };
  struct Cell {
    Kind kind = Kind::kEmpty;
    std::uint8_t text_size = 0;
    std::int64_t int_value = 0;
    double real_value = 0.0;
    std::array<char, kMaxText> text{};
  };
  Cell* At(std::size_t column);

  std::vector<Cell> cells_;
  bool truncated_ = false;
};

// Formats a double as the shortest text that parses back to the same value ("nan", "inf",
// "-inf" for non-finite values); `out` must hold 32 chars. Returns the chars written.
std::size_t FormatExactDouble(double value, char* out);

}  // namespace pointguard::app
