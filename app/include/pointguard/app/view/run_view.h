#pragma once
// `pointguard view RUN_DIR`: RUN_DIR/view.html, one self-contained page (three.js bundled in,
// nothing fetched) showing a recorded run (`run`, `demo` or `scenario` output) in 3-D: the
// robot's capsules posed from log.csv's joint values and coloured by zone, the closest pair's
// line, the gaze capsules while on, the targets and goals, a time slider and real-time
// playback, and the d, f(d) and F curves of Fig. 7 with a cursor.
//
// log.csv holds q at every tick but not the primitives: the page's poses are recomputed with
// the model (forward kinematics, the collision world, the gaze capsules from the camera to each
// goal as the controller builds them), and every tick's recomputed closest distance is compared
// with the logged d. What log.csv does not hold is not shown: the walking legs stand at their
// standing pose, a held object is not drawn.
#include <cstdint>
#include <filesystem>
#include <string>

namespace pointguard::app::view {

struct ViewOptions {
  std::filesystem::path run_dir;
  std::filesystem::path model;  // empty: summary.json's run.model, else the default humanoid
  std::filesystem::path out;    // empty: RUN_DIR/view.html
};

struct ViewReport {
  std::filesystem::path path;
  std::uintmax_t bytes = 0;
  std::int64_t ticks = 0;
  std::int64_t closest_checked = 0;     // ticks with a logged d
  std::int64_t closest_mismatches = 0;  // ... whose recomputed d differs from it by > 1 um
};

// Throws std::runtime_error naming the file, column or field for a missing or malformed input.
ViewReport WriteRunView(const ViewOptions& options);

// The page without data: the template with its script (the bundled three.js viewer).
std::string_view ViewPageTemplate();
std::string_view ViewScript();

}  // namespace pointguard::app::view
