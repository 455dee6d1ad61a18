#pragma once
// `pointguard replay RUN_DIR --check`: re-runs a recorded run and compares the logs.
//
// Each kind of run (scenario, dataset, sim, ...) registers how to re-run itself from its
// recorded inputs. The kind and the inputs come from the run's summary.json:
//   "run": {"kind": "scenario", ...whatever the kind needs to repeat itself...}
// The re-run writes OUT/log.csv, which is compared with RUN_DIR/log.csv bit for bit.
// `--against LOG` skips the re-run and compares RUN_DIR/log.csv with LOG.
#include <functional>
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace pointguard::app {

struct ReplayRequest {
  std::string recorded_dir{};  // the run being replayed
  nlohmann::json summary{};    // its summary.json
  std::string out_dir{};       // where the re-run writes its log.csv (exists; files are overwritten)
};
// Re-runs the recorded run into request.out_dir; throws on bad input.
using ReplayRunner = std::function<void(const ReplayRequest& request)>;

// Call from a namespace-scope initialiser, like RegisterCommand. Throws std::logic_error
// for a kind registered twice.
bool RegisterReplayKind(std::string kind, ReplayRunner runner);
std::vector<std::string> ReplayKinds();  // sorted

struct ReplayOptions {
  std::string run_dir{};   // recorded run: RUN_DIR/log.csv, RUN_DIR/summary.json
  bool check = false;    // compare the logs; a difference is exit code 1
  std::string against{};   // compare with this log instead of re-running
  std::string out_dir{};   // re-run output; default RUN_DIR/replay
};

// Returns the exit code: 0 replayed (and, with check, equal); 1 the logs differ. Reports
// the comparison on `out`. Throws std::runtime_error naming the file and field for a run
// that cannot be replayed (no summary, unknown kind, unreadable log).
int RunReplay(const ReplayOptions& options, std::ostream& out);

}  // namespace pointguard::app
