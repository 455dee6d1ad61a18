#pragma once
// Replay regression: compares a recorded log with a replayed one, bit for bit.
//
// The writer prints every double as its shortest round-trip text, so two cells hold the same
// bits exactly when their texts are equal; comparing text is comparing bits.
#include <cstdint>
#include <string>

#include "pointguard/app/record/csv_reader.h"

namespace pointguard::app {

// Invariant: equal == (kind == Kind::kEqual). For kValue, `row` and `column` locate the
// first differing cell in row-major order (earliest tick first), `tick` is that row's tick
// column when the log has one (else the row index), and the two texts differ.
struct LogComparison {
  enum class Kind { kEqual, kColumns, kRowCount, kValue };
  Kind kind = Kind::kEqual;
  bool equal = true;
  std::size_t rows_compared = 0;  // rows that were equal before the first difference
  std::size_t row = 0;
  std::string tick{};               // the "tick" cell of that row in the recorded log
  std::string column{};
  std::string recorded{};           // the recorded cell (kValue), or a description
  std::string replayed{};

  // "equal: 1200 rows bit for bit" or, e.g., "tick 417 (row 417), column 'd_m': recorded
  // 0.031250000000000007, replayed 0.03125".
  std::string Describe() const;
};

LogComparison CompareLogs(const LogTable& recorded, const LogTable& replayed);

}  // namespace pointguard::app
