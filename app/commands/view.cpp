// `pointguard view RUN_DIR`: RUN_DIR/view.html, the run in 3-D in any browser (self-contained).
#include <iostream>
#include <memory>

#include "pointguard/app/command.h"
#include "pointguard/app/view/run_view.h"

namespace {

const bool kViewRegistered = pointguard::app::RegisterCommand(
    "view", "RUN_DIR/view.html: a recorded run in 3-D in the browser (one self-contained file)", [](CLI::App& cmd) {
      auto opts = std::make_shared<pointguard::app::view::ViewOptions>();
      cmd.add_option("run_dir", opts->run_dir, "a run, demo or scenario output directory (log.csv, summary.json)")
          ->required();
      cmd.add_option("--model", opts->model, "the run's robot model YAML (default: summary.json's, else humanoid.yaml)");
      cmd.add_option("--out", opts->out, "the page to write (default RUN_DIR/view.html)");
      return [opts] {
        const pointguard::app::view::ViewReport r = pointguard::app::view::WriteRunView(*opts);
        std::cout << r.path.string() << "\n";
        std::cout << "view: " << r.ticks << " ticks, " << (r.bytes + 512 * 1024) / (1024 * 1024) << " MB";
        if (r.closest_checked > 0) {
          std::cout << "; recomputed closest distance equals the log's at " << r.closest_checked - r.closest_mismatches
                    << " of " << r.closest_checked << " ticks";
          if (r.closest_mismatches > 0) std::cout << " (walking legs and held objects are not in log.csv)";
        }
        std::cout << "\n";
        return 0;
      };
    });

}  // namespace
