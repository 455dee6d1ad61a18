// The command line on bad or unusual input (issue: exit 0 on garbage, unclear messages): each
// case through the built binary, with its exit code and the message it must give.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "pointguard/app/generate/dataset_generator.h"
#include "support/scratch_dir.h"

namespace pointguard::app {
namespace {

namespace fs = std::filesystem;
using pointguard::testing::ScratchDir;

struct CliRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

CliRun Pointguard(const std::string& args) {
  const std::string command = std::string(POINTGUARD_BINARY_DIR) + "/bin/pointguard " + args + " 2>&1";
  CliRun run;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  std::size_t n = 0;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) run.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

void ExpectError(const CliRun& run, int code, const std::string& message) {
  EXPECT_EQ(run.exit_code, code) << run.output;
  EXPECT_NE(run.output.find(message), std::string::npos) << "expected '" << message << "' in:\n" << run.output;
}

// A 1 s generated dataset (tiny images), for `track`.
fs::path SmallDataset(const ScratchDir& dir) {
  GenerateOptions g;
  g.scenario = "static";
  g.out = dir / "dataset";
  g.duration_s = 1.0;
  g.width_px = 320;
  g.height_px = 240;
  GenerateDataset(g);
  return g.out;
}

TEST(CliBadInput, TrackWithNoUsableFrameExitsOne) {
  const ScratchDir dir;
  const fs::path dataset = SmallDataset(dir);
  for (const char* camera : {"cam0", "cam1"}) {
    for (const auto& entry : fs::directory_iterator(dataset / "mav0" / camera / "data")) {
      std::ofstream(entry.path(), std::ios::trunc) << "not a png";
    }
  }
  ExpectError(Pointguard("track --dataset " + dataset.string() + " --out " + dir.File("unreadable")), 1,
              dataset.string() + ": none of its 10 frames could be used");
  EXPECT_TRUE(fs::exists(dir / "unreadable" / "summary.json")) << "outputs kept for inspection";
  for (const char* camera : {"cam0", "cam1"}) {
    std::ofstream(dataset / "mav0" / camera / "data.csv", std::ios::trunc) << "#timestamp [ns],filename\n";
  }
  ExpectError(Pointguard("track --dataset " + dataset.string() + " --out " + dir.File("empty")), 1,
              dataset.string() + ": has no frames");
}

TEST(CliBadInput, PlotAndReplayOfATrackOutputSayWhatItIs) {
  const ScratchDir dir;
  const fs::path dataset = SmallDataset(dir);
  const CliRun track = Pointguard("track --dataset " + dataset.string() + " --out " + dir.File("track"));
  ASSERT_EQ(track.exit_code, 0) << track.output;
  for (const std::string command : {"plot", "replay"}) {
    ExpectError(Pointguard(command + " " + dir.File("track") + (command == "replay" ? " --check" : "")), 1,
                "is a `pointguard track` output (targets.csv, summary.json: perception alone, no control log); "
                "`pointguard " + command + "` takes the output directory of `run`, `demo` or `scenario`");
  }
}

TEST(CliBadInput, PlotOfALogWithoutAFiniteValueFails) {
  const ScratchDir dir;
  dir.Write("nan/log.csv", "tick,t_ns,force_mps,d_m,f_d\n0,0,nan,nan,nan\n1,5000000,,,\n");
  ExpectError(Pointguard("plot " + dir.File("nan")), 1, "force_mps, d_m and f_d hold no finite value in its 2 rows");
  EXPECT_FALSE(fs::exists(dir / "nan" / "fig7.png"));
}

TEST(CliBadInput, NoPlotsListsNoPlotsAmongTheOutputs) {
  const ScratchDir dir;
  const CliRun run = Pointguard("run --sim static --duration 0.3 --no-dds --no-plots --no-video --out " + dir.File("run"));
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("/ (log.csv, targets.csv, inputs.csv, summary.json)\n"), std::string::npos) << run.output;
}

TEST(CliBadInput, AMistypedCommandSuggestsTheNearestOne) {
  ExpectError(Pointguard("trak --dataset x"), 2, "pointguard: 'trak' is not a command (did you mean 'track'?)");
  ExpectError(Pointguard("frobnicate"), 2, "pointguard: 'frobnicate' is not a command; `pointguard --help` lists them");
}

TEST(CliBadInput, OptionValuesOutOfRangeNameTheOptionAndTheRange) {
  const CliRun random = Pointguard("scenario --random -3");
  EXPECT_EQ(random.exit_code, 2) << random.output;
  EXPECT_NE(random.output.find("--random: Value -3 not in range 0 to 1000000"), std::string::npos) << random.output;
  EXPECT_LT(random.output.size(), 400u) << "no 300-digit bound: " << random.output;
  const CliRun max_age = Pointguard("control-node --max-age 0 --duration 0.1");
  EXPECT_EQ(max_age.exit_code, 2) << max_age.output;
  EXPECT_NE(max_age.output.find("--max-age: '0' is not a number of seconds in (0, 3600]"), std::string::npos)
      << max_age.output;
  EXPECT_EQ(max_age.output.find("TargetGateConfig"), std::string::npos) << max_age.output;
}

TEST(CliBadInput, ControlNodeTargetsTakeEachIdAndHandOnce) {
  ExpectError(Pointguard("control-node --targets 0:right,0:left --duration 0.1"), 1,
              "--targets: '0:left': id 0 is already given as '0:right'; one hand per id");
  ExpectError(Pointguard("control-node --targets 0:right,1:right --duration 0.1"), 1,
              "--targets: '1:right': that hand already follows '0:right'; one target per hand");
}

TEST(CliBadInput, AModelThatIsNotYamlIsNotQuotedWhole) {
  const ScratchDir dir;
  std::string text;
  for (int i = 0; i < 40; ++i) text += "user" + std::to_string(i) + ":x:" + std::to_string(1000 + i) + ":1000::/home:/bin/sh\n";
  dir.Write("passwd", text);
  const CliRun run = Pointguard("scenario arms_crossing --model " + dir.File("passwd") + " --out " + dir.File("out"));
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(dir.File("passwd")), std::string::npos) << run.output;
  EXPECT_EQ(run.output.find("user39"), std::string::npos) << "the file is not quoted whole:\n" << run.output;
  EXPECT_LT(run.output.size(), 600u) << run.output;
}

}  // namespace
}  // namespace pointguard::app
