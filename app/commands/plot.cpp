// `pointguard plot RUN_DIR`: the paper's Fig. 7 (F, d with d_a/d_b, f(d), pair switches) as a
// PNG, plus the hand-target error and tracked-vs-true target plots when the log has them.
#include <iostream>
#include <memory>
#include <string>

#include "pointguard/app/command.h"
#include "pointguard/app/plot/run_plots.h"

namespace {

struct PlotOptions {
  std::string run_dir;
  std::string out;
};

const bool kPlotRegistered = pointguard::app::RegisterCommand(
    "plot", "virtual force, closest distance and blending plots of a run (Fig. 7) as PNG",
    [](CLI::App& cmd) {
      auto opts = std::make_shared<PlotOptions>();
      cmd.add_option("run_dir", opts->run_dir, "run directory with log.csv (and summary.json for d_a, d_b)")
          ->required();
      cmd.add_option("--out", opts->out, "Fig. 7 PNG path (default RUN_DIR/fig7.png); other plots go beside it");
      return [opts] {
        for (const std::string& path : pointguard::app::PlotRun(opts->run_dir, opts->out)) {
          std::cout << path << "\n";
        }
        return 0;
      };
    });

}  // namespace
