#include "pointguard/app/record/log_compare.h"

#include <algorithm>

namespace pointguard::app {
namespace {
std::string JoinColumns(const std::vector<std::string>& columns) {
  std::string joined;
  for (const auto& c : columns) joined += (joined.empty() ? "" : ",") + c;
  return joined;
}
}  // namespace

std::string LogComparison::Describe() const {
  switch (kind) {
    case Kind::kEqual:
      return "equal: " + std::to_string(rows_compared) + " rows bit for bit";
    case Kind::kColumns:
      return "columns differ: recorded [" + recorded + "], replayed [" + replayed + "]";
    case Kind::kRowCount:
      return "row counts differ after " + std::to_string(rows_compared) +
             " equal rows: recorded " + recorded + ", replayed " + replayed;
    case Kind::kValue:
      return "tick " + tick + " (row " + std::to_string(row) + "), column '" + column +
             "': recorded " + recorded + ", replayed " + replayed;
  }
  return {};
}

LogComparison CompareLogs(const LogTable& recorded, const LogTable& replayed) {
  LogComparison result;
  const auto mismatch = [&](LogComparison::Kind kind) {
    result.kind = kind;
    result.equal = false;
    return result;
  };
  if (recorded.columns() != replayed.columns()) {
    result.recorded = JoinColumns(recorded.columns());
    result.replayed = JoinColumns(replayed.columns());
    return mismatch(LogComparison::Kind::kColumns);
  }
  const auto tick_column = recorded.Find("tick");
  const std::size_t columns = recorded.columns().size();
  const std::size_t common_rows = std::min(recorded.rows(), replayed.rows());
  for (std::size_t r = 0; r < common_rows; ++r) {
    for (std::size_t c = 0; c < columns; ++c) {
      if (recorded.Cell(r, c) == replayed.Cell(r, c)) continue;
      result.rows_compared = r;
      result.row = r;
      result.tick = tick_column ? std::string(recorded.Cell(r, *tick_column)) : std::to_string(r);
      result.column = recorded.columns()[c];
      result.recorded = recorded.Cell(r, c).empty() ? "(empty)" : std::string(recorded.Cell(r, c));
      result.replayed = replayed.Cell(r, c).empty() ? "(empty)" : std::string(replayed.Cell(r, c));
      return mismatch(LogComparison::Kind::kValue);
    }
  }
  result.rows_compared = common_rows;
  if (recorded.rows() != replayed.rows()) {
    result.row = common_rows;
    result.recorded = std::to_string(recorded.rows()) + " rows";
    result.replayed = std::to_string(replayed.rows()) + " rows";
    return mismatch(LogComparison::Kind::kRowCount);
  }
  return result;
}

}  // namespace pointguard::app
