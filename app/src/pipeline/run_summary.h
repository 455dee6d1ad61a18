#pragma once
// summary.json of a `pointguard run`: the driver's timing, the run block replay re-runs from,
// perception's statistics and the control metrics.
#include <nlohmann/json.hpp>

#include "drivers.h"

namespace pointguard::app {

// The driver's own fields (wall time, deadline misses, and for real time the loop's lateness).
nlohmann::json DriverJson(const LockstepResult& result);
nlohmann::json DriverJson(const RealtimeResult& result);

// Adds everything else to `summary`, which holds DriverJson's fields; the files are closed.
void AddRunSummary(const RunSetup& s, const ClosedLoop& loop, const Recorder& rec, nlohmann::json& summary);

}  // namespace pointguard::app
