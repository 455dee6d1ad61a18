#include "pointguard/app/record/replay.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <ostream>
#include <stdexcept>

#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/log_compare.h"
#include "pointguard/app/record/run_dir.h"
#include "pointguard/app/record/summary.h"

namespace pointguard::app {
namespace {

std::map<std::string, ReplayRunner>& ReplayRegistry() {
  static std::map<std::string, ReplayRunner> registry;  // safe across static initialisers
  return registry;
}

std::string KnownKinds() {
  std::string known;
  for (const auto& kind : ReplayKinds()) known += (known.empty() ? "" : ", ") + kind;
  return known.empty() ? "none registered" : known;
}

// Re-runs the recorded run; returns the replayed log's path.
std::string ReRun(const ReplayOptions& options) {
  namespace fs = std::filesystem;
  const std::string summary_path = (fs::path(options.run_dir) / "summary.json").string();
  if (!fs::exists(summary_path)) {
    throw std::runtime_error(summary_path + ": missing; a run is replayed from its summary's \"run\" block");
  }
  const nlohmann::json summary = ReadJsonFile(summary_path);
  const auto run = summary.find("run");
  if (run == summary.end() || !run->is_object() || !run->contains("kind") || !(*run)["kind"].is_string()) {
    // A scenario's summary has no run block: scenarios are deterministic, rerunning one is its replay.
    const std::string what = summary.contains("scenario") || summary.contains("trials")
                                 ? "; this is a `pointguard scenario` output: run the scenario again, or compare two "
                                   "logs with --against LOG"
                                 : "; replay takes the output of `pointguard run` or `demo`";
    throw std::runtime_error(summary_path + ": run.kind: missing (no \"run\": {\"kind\": ...} block)" + what);
  }
  const std::string kind = (*run)["kind"].get<std::string>();
  const auto it = ReplayRegistry().find(kind);
  if (it == ReplayRegistry().end()) {
    throw std::runtime_error(summary_path + ": run.kind: '" + kind +
                             "' cannot be replayed (replayable kinds: " + KnownKinds() +
                             "); use --against LOG to compare two logs");
  }
  const fs::path out = options.out_dir.empty() ? fs::path(options.run_dir) / "replay" : fs::path(options.out_dir);
  if (fs::weakly_canonical(out) == fs::weakly_canonical(options.run_dir)) {
    throw std::runtime_error(out.string() + ": the replay would overwrite the recorded run");
  }
  // Nothing is deleted: the re-run overwrites its own files, so a mistyped --out cannot
  // remove anything.
  fs::create_directories(out);
  it->second(ReplayRequest{options.run_dir, summary, out.string()});
  return (out / "log.csv").string();
}

}  // namespace

bool RegisterReplayKind(std::string kind, ReplayRunner runner) {
  if (!ReplayRegistry().emplace(kind, std::move(runner)).second) {
    throw std::logic_error("pointguard: replay kind '" + kind + "' registered twice");
  }
  return true;
}

std::vector<std::string> ReplayKinds() {
  std::vector<std::string> kinds;
  for (const auto& [kind, runner] : ReplayRegistry()) kinds.push_back(kind);
  return kinds;
}

int RunReplay(const ReplayOptions& options, std::ostream& out) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(options.run_dir)) {
    throw std::runtime_error(options.run_dir + ": not a run directory (it does not exist)");
  }
  RequireRunLog(options.run_dir, "replay");
  const std::string recorded_path = (fs::path(options.run_dir) / "log.csv").string();
  const LogTable recorded = ReadCsvLog(recorded_path);
  const std::string replayed_path = options.against.empty() ? ReRun(options) : options.against;
  if (!options.check && options.against.empty()) {
    out << "replayed " << options.run_dir << " into " << replayed_path << "\n";
    return 0;
  }
  const LogComparison comparison = CompareLogs(recorded, ReadCsvLog(replayed_path));
  out << (comparison.equal ? "replay check passed: " : "replay check FAILED: ") << recorded_path
      << " vs " << replayed_path << ": " << comparison.Describe() << "\n";
  return comparison.equal ? 0 : 1;
}

}  // namespace pointguard::app
