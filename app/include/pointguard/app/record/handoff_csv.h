#pragma once
// inputs.csv: every hand-off as the control thread received it (tick, delivery time, the
// tracks and X_WF), the stream a real-time run is replayed from. The schema is written here
// once, for the writer and the reader.
#include <cstdint>
#include <string>
#include <vector>

#include "pointguard/app/pipeline/target_handoff.h"
#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/log_row.h"

namespace pointguard::app {

// One row of inputs.csv.
struct RecordedHandoff {
  std::int64_t tick = 0;    // the control tick it was delivered before
  std::int64_t now_ns = 0;  // [ns] the delivery time
  TargetHandoff handoff;
};

// The columns, in order.
std::vector<std::string> HandoffColumns();
// Fills `row` (of HandoffColumns()) without allocating.
void FillHandoffRow(std::int64_t tick, std::int64_t now_ns, const TargetHandoff& handoff, LogRow& row);
// Every row of a table read from inputs.csv; throws std::runtime_error naming the file and
// the column that is missing or not a number.
std::vector<RecordedHandoff> ReadHandoffs(const LogTable& inputs);

}  // namespace pointguard::app
