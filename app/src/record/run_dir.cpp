#include "pointguard/app/record/run_dir.h"

#include <stdexcept>
#include <string>

namespace pointguard::app {

void RequireRunLog(const std::filesystem::path& dir, std::string_view command) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (fs::is_regular_file(dir / "log.csv", error)) return;
  const std::string takes = "; `pointguard " + std::string(command) + "` takes the output directory of `run`, `demo` or "
                            "`scenario` (with its log.csv)";
  const auto has = [&](const char* name) { return fs::exists(dir / name, error); };
  std::string what;
  if (has("targets.csv") && has("summary.json")) {
    what = "a `pointguard track` output (targets.csv, summary.json: perception alone, no control log)";
  } else if (has("mav0") || (has("cam0") && has("cam1"))) {
    what = "a stereo dataset (run it with `pointguard run --dataset`)";
  } else {
    what = "not a run directory";
  }
  throw std::runtime_error((dir / "log.csv").string() + ": missing: " + dir.string() + " is " + what + takes);
}

}  // namespace pointguard::app
