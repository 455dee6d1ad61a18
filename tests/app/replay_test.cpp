#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "pointguard/app/record/csv_reader.h"
#include "pointguard/app/record/csv_writer.h"
#include "pointguard/app/record/log_compare.h"
#include "pointguard/app/record/replay.h"
#include "pointguard/app/record/summary.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

const std::string kData = std::string(POINTGUARD_SOURCE_DIR) + "/tests/app/data/runtime_replay";

TEST(CompareLogs, IdenticalLogsAreEqual) {
  const LogTable log = ReadCsvLog(kData + "/run/log.csv");
  const LogComparison result = CompareLogs(log, ReadCsvLog(kData + "/run/log.csv"));
  EXPECT_TRUE(result.equal);
  EXPECT_EQ(result.kind, LogComparison::Kind::kEqual);
  EXPECT_EQ(result.Describe(), "equal: 40 rows bit for bit");
}

TEST(CompareLogs, OneUlpIsReportedWithItsTickFieldAndBothValues) {
  const LogComparison result =
      CompareLogs(ReadCsvLog(kData + "/run/log.csv"), ReadCsvLog(kData + "/changed_log.csv"));
  ASSERT_FALSE(result.equal);
  EXPECT_EQ(result.kind, LogComparison::Kind::kValue);
  EXPECT_EQ(result.tick, "27");
  EXPECT_EQ(result.row, 27u);
  EXPECT_EQ(result.column, "d_m");
  EXPECT_EQ(result.rows_compared, 27u);
  EXPECT_EQ(result.Describe(),
            "tick 27 (row 27), column 'd_m': recorded 0.03667097438751838, replayed 0.03667097438751839");
}

TEST(CompareLogs, ColumnAndLengthDifferencesAreReported) {
  const LogTable a = ParseCsvLog("tick,d_m\n0,1\n1,2\n", "a.csv");
  const LogComparison columns = CompareLogs(a, ParseCsvLog("tick,f_d\n0,1\n1,2\n", "b.csv"));
  EXPECT_EQ(columns.kind, LogComparison::Kind::kColumns);
  EXPECT_EQ(columns.Describe(), "columns differ: recorded [tick,d_m], replayed [tick,f_d]");
  const LogComparison shorter = CompareLogs(a, ParseCsvLog("tick,d_m\n0,1\n", "c.csv"));
  EXPECT_EQ(shorter.kind, LogComparison::Kind::kRowCount);
  EXPECT_EQ(shorter.Describe(), "row counts differ after 1 equal rows: recorded 2 rows, replayed 1 rows");
  const LogComparison empty_cell = CompareLogs(a, ParseCsvLog("tick,d_m\n0,1\n1,\n", "d.csv"));
  EXPECT_EQ(empty_cell.replayed, "(empty)");
  const LogComparison no_tick = CompareLogs(ParseCsvLog("x\n1\n2\n", "e"), ParseCsvLog("x\n1\n3\n", "f"));
  EXPECT_EQ(no_tick.tick, "1") << "without a tick column the row index stands in";
}

TEST(RunReplay, AgainstALogComparesWithoutReRunning) {
  std::ostringstream out;
  EXPECT_EQ(RunReplay({.run_dir = kData + "/run", .check = true, .against = kData + "/run/log.csv"}, out), 0);
  EXPECT_NE(out.str().find("equal: 40 rows bit for bit"), std::string::npos) << out.str();
  out.str("");
  EXPECT_EQ(RunReplay({.run_dir = kData + "/run", .check = true, .against = kData + "/changed_log.csv"}, out), 1);
  EXPECT_NE(out.str().find("tick 27 (row 27), column 'd_m'"), std::string::npos) << out.str();
}

// Two replay kinds for the test: one repeats the recorded log exactly, one perturbs a value.
void CopyLog(const ReplayRequest& request, bool perturb) {
  const LogTable recorded = ReadCsvLog(request.recorded_dir + "/log.csv");
  std::vector<std::string> columns = recorded.columns();
  CsvLogWriter log(request.out_dir + "/log.csv", LogSchema(columns));
  for (std::size_t r = 0; r < recorded.rows(); ++r) {
    LogRow* row = log.BeginRow();
    for (std::size_t c = 0; c < columns.size(); ++c) row->Set(c, recorded.Cell(r, c));
    if (perturb && r == 3) row->Set(1, "999");
    log.CommitRow();
  }
}
const bool kExact = RegisterReplayKind("test_exact", [](const ReplayRequest& r) { CopyLog(r, false); });
const bool kPerturbed = RegisterReplayKind("test_perturbed", [](const ReplayRequest& r) { CopyLog(r, true); });

std::string MakeRun(const pointguard::testing::ScratchDir& dir, const std::string& kind) {
  const std::string run = dir.File("run");
  std::filesystem::create_directories(run);
  std::filesystem::copy_file(kData + "/run/log.csv", run + "/log.csv");
  WriteJsonFile(run + "/summary.json", {{"run", {{"kind", kind}}}});
  return run;
}

TEST(RunReplay, ReRunsThroughTheRegisteredKindAndChecks) {
  ASSERT_TRUE(kExact && kPerturbed);
  pointguard::testing::ScratchDir dir;
  std::ostringstream out;
  EXPECT_EQ(RunReplay({.run_dir = MakeRun(dir, "test_exact"), .check = true}, out), 0) << out.str();
  EXPECT_TRUE(std::filesystem::exists(dir.File("run/replay/log.csv"))) << "default output RUN_DIR/replay";
  EXPECT_NE(out.str().find("equal"), std::string::npos) << out.str();
}

TEST(RunReplay, ADifferingReRunFailsTheCheckAtItsFirstTick) {
  pointguard::testing::ScratchDir dir;
  std::ostringstream out;
  const std::string run = MakeRun(dir, "test_perturbed");
  EXPECT_EQ(RunReplay({.run_dir = run, .check = true, .out_dir = dir.File("again")}, out), 1);
  EXPECT_NE(out.str().find("tick 3 (row 3), column 'tick': recorded 3, replayed 999"), std::string::npos)
      << out.str();
  out.str("");
  EXPECT_EQ(RunReplay({.run_dir = run, .out_dir = dir.File("again")}, out), 0) << "without --check no comparison";
  EXPECT_THROW(RunReplay({.run_dir = run, .out_dir = run}, out), std::runtime_error)
      << "a replay must never overwrite the recorded run";
}

TEST(RunReplay, UnreplayableRunsAreClearErrors) {
  pointguard::testing::ScratchDir dir;
  std::ostringstream out;
  try {
    RunReplay({.run_dir = kData + "/run", .check = true, .out_dir = dir.File("out")}, out);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("run.kind: 'fixture' cannot be replayed"), std::string::npos) << what;
    EXPECT_NE(what.find("test_exact, test_perturbed"), std::string::npos) << "lists the known kinds: " << what;
  }
  EXPECT_THROW(RunReplay({.run_dir = dir.File("missing"), .check = true}, out), std::runtime_error);
  std::filesystem::create_directories(dir.File("bare"));
  std::filesystem::copy_file(kData + "/run/log.csv", dir.File("bare/log.csv"));
  EXPECT_THROW(RunReplay({.run_dir = dir.File("bare"), .check = true}, out), std::runtime_error)
      << "no summary.json";
  EXPECT_THROW(RegisterReplayKind("test_exact", [](const ReplayRequest&) {}), std::logic_error);
  // A scenario's output has no run block: the message says what to do instead.
  std::filesystem::create_directories(dir.File("scenario"));
  std::filesystem::copy_file(kData + "/run/log.csv", dir.File("scenario/log.csv"));
  std::ofstream(dir.File("scenario/summary.json")) << R"({"scenario": "arms_crossing", "ticks": 1200})";
  try {
    RunReplay({.run_dir = dir.File("scenario"), .check = true}, out);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("summary.json: run.kind: missing"), std::string::npos) << what;
    EXPECT_NE(what.find("a `pointguard scenario` output: run the scenario again"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace pointguard::app
