// Lives in tests/app: it renders its dataset with the app's generator.
// Acceptance of `track` at range: the `step_away` pair (7 cm tag36h11, 1 m to 3 m in 0.25 m
// steps) in front of a 752x480 rig with EuRoC's intrinsics and distortion, on another seed
// and noise than the one the policy was tuned on (seed 1, noise 1), measured against plain
// libapriltag at quad_decimate 1 on the same images.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/range_report.h"
#include "pointguard/perception/track_run.h"
#include "support/scratch_dir.h"

namespace pointguard::perception {
namespace {

std::filesystem::path StepAway(const std::filesystem::path& dir) {
  app::GenerateOptions options;
  options.scenario = "step_away";
  options.duration_s = 13.5;  // 1.5 s a step, 135 frames
  options.tag_size_m = 0.07;
  options.noise_sigma = 2;
  options.seed = 5;
  options.rig_dir = std::filesystem::path(POINTGUARD_SOURCE_DIR) / "tests" / "data" / "euroc_mh01";
  options.out = dir;
  app::GenerateDataset(options);
  return dir;
}

TEST(TrackRange, StepAwayToThreeMetresAsDetectedAsLibapriltagAtFullResolutionAndAccurateInEveryBand) {
  pointguard::testing::ScratchDir dir;
  const auto dataset = StepAway(dir / "step_away");
  const RangeReport report = MeasureRange(dataset);
  std::ostringstream table;
  PrintRangeReport(report, table);
  ASSERT_GE(report.bands.size(), 9u) << table.str();
  EXPECT_NEAR(report.bands.front().depth_m, 1.0, 1e-9) << table.str();
  EXPECT_NEAR(report.bands.back().depth_m, 3.0, 1e-9) << table.str();
  for (std::size_t i = 0; i < 2; ++i) {
    std::size_t d1 = 0, ours_where_d1 = 0;
    for (const DistanceBand& band : report.bands) {
      const BandTarget& t = band.targets[i];
      d1 += t.plain_d1;
      ours_where_d1 += t.ours_where_d1;
      // <= 0.2 % of depth in every band out to 3 m (11 px across the tag), where the tags'
      // whole patterns are fitted (tag_template_fit.h).
      if (t.ours > 0) {
        EXPECT_LE(t.ours_rel_rmse, 0.002) << "target " << i << " at " << band.depth_m << " m\n" << table.str();
      }
    }
    ASSERT_GT(d1, 100u) << "libapriltag at decimate 1 sees target " << i << " in most frames\n" << table.str();
    EXPECT_GE(static_cast<double>(ours_where_d1), 0.98 * static_cast<double>(d1))
        << "target " << i << "\n" << table.str();
  }
  // Far bands are where a decimation of 2 fails: the comparison must show it.
  const BandTarget& far = report.bands.back().targets[0];
  EXPECT_LT(far.plain_d2, far.plain_d1) << table.str();
}

// Every row of targets.csv more than 5 cm from the truth is a prediction, flagged in
// targets_state.csv; and no prediction is written once its sigma exceeds the bound.
TEST(TrackRange, StepAwayPredictionsAreFlaggedAndBoundedBySigma) {
  pointguard::testing::ScratchDir dir;
  const auto dataset = StepAway(dir / "step_away");
  TrackOptions options;
  options.dataset = dataset;
  options.out = dir / "out";
  std::ostringstream log;
  const TrackSummary summary = RunTrack(options, log);
  for (const TargetTrackSummary& t : summary.targets) {
    EXPECT_EQ(t.unflagged_far_rows, 0u) << "target " << t.id;
    EXPECT_GE(t.detection_rate, 0.98) << "target " << t.id;
  }
  const datasets::EurocReader reader(dataset);
  std::ifstream rows(dir / "out" / "targets.csv"), states(dir / "out" / "targets_state.csv");
  std::string row, state;
  std::getline(rows, row);
  std::getline(states, state);
  EXPECT_EQ(state, "#timestamp [ns],id,state,predicted,position_sigma [m]");
  std::size_t n = 0;
  while (std::getline(rows, row)) {
    ASSERT_TRUE(std::getline(states, state)) << "one state row per targets.csv row";
    std::int64_t t_ns = 0, t_state = 0;
    int id = 0, id_state = 0, predicted = 0;
    double x = 0, y = 0, z = 0, sigma = 0;
    char name[16] = {};
    ASSERT_EQ(std::sscanf(row.c_str(), "%ld,%d,%lf,%lf,%lf", &t_ns, &id, &x, &y, &z), 5) << row;
    ASSERT_EQ(std::sscanf(state.c_str(), "%ld,%d,%15[a-z],%d,%lf", &t_state, &id_state, name, &predicted, &sigma), 5)
        << state;
    ASSERT_EQ(t_ns, t_state);
    ASSERT_EQ(id, id_state);
    EXPECT_NE(std::string(name), "lost") << "lost targets are not written: " << state;
    if (predicted) {
      EXPECT_LE(sigma, TrackerSettings{}.max_coast_sigma_m) << state;
    }
    for (const datasets::TargetPoint& p : reader.TruthAt(t_ns)) {
      if (p.id != id) continue;
      const double error = (p.p_BT - Eigen::Vector3d(x, y, z)).norm();
      if (error > 0.05) {
        EXPECT_EQ(predicted, 1) << "a row " << error << " m off must be flagged: " << state;
      }
    }
    ++n;
  }
  EXPECT_FALSE(std::getline(states, state)) << "no state row without its targets.csv row";
  EXPECT_EQ(n, summary.targets[0].rows + summary.targets[1].rows);
}

}  // namespace
}  // namespace pointguard::perception
