// Lockstep throughput of `pointguard run --dataset` (issue 8: a 60 s 640x480 dataset at 10x
// real time or faster on one core), and where the time goes, side by side in one run:
//   decode_opencv    the dataset's PNGs through cv::imread, for reference
//   decode_only      the dataset's PNG pairs read and decoded as a run does, nothing else
//   no_video         the whole run without stereo.mp4 (perception, control, log, plots)
//   video_mpeg4      ... with the annotated video in MPEG-4 part 2: `run`'s default, the goal
//   video_h264       ... with H.264, the demo's codec (OpenCV drives libx264 at its default preset)
// The process is pinned to one core first. The dataset (`generate arc`, clean, 640x480,
// 10 Hz) is rendered once into the build tree and reused; POINTGUARD_BENCH_DATASET_SECONDS
// changes its length (default 60). Counters: rt_factor = run seconds / wall seconds,
// cpu_rt_factor = run seconds / CPU seconds (the figure a loaded machine cannot distort).
#include <benchmark/benchmark.h>

#include <sched.h>
#include <sys/resource.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/app/pipeline/run_pipeline.h"
#include "pointguard/app/runtime/realtime.h"
#include "pointguard/perception/frame_source.h"

#include <opencv2/imgcodecs.hpp>

namespace {

namespace fs = std::filesystem;
using namespace pointguard;

double DatasetSeconds() {
  const char* env = std::getenv("POINTGUARD_BENCH_DATASET_SECONDS");
  const double seconds = env != nullptr ? std::atof(env) : 60.0;
  return seconds > 0.0 ? seconds : 60.0;
}

const fs::path& Dataset() {
  static const fs::path dir = [] {
    const double seconds = DatasetSeconds();
    const fs::path path = fs::path(POINTGUARD_BINARY_DIR) / "bench-data" /
                          ("arc-640x480-" + std::to_string(static_cast<int>(seconds)) + "s");
    if (!fs::exists(path / "mav0" / "cam1" / "data.csv")) {
      std::fprintf(stderr, "generating %s (once)...\n", path.c_str());
      app::GenerateOptions g;
      g.scenario = "arc";
      g.out = path;
      g.duration_s = seconds;
      app::GenerateDataset(g);
    }
    return path;
  }();
  return dir;
}

double CpuSeconds() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

void Report(benchmark::State& state, double run_s, double wall_s, double cpu_s) {
  state.counters["run_s"] = run_s;
  state.counters["wall_s"] = wall_s;
  state.counters["cpu_s"] = cpu_s;
  state.counters["rt_factor"] = run_s / wall_s;
  state.counters["cpu_rt_factor"] = run_s / cpu_s;
}

void BM_DatasetDecodeOnly(benchmark::State& state) {
  const fs::path& dataset = Dataset();
  for (auto _ : state) {
    const double cpu0 = CpuSeconds();
    const auto wall0 = std::chrono::steady_clock::now();
    perception::DatasetFrameSource source(dataset);
    datasets::StereoFrame frame;
    std::size_t frames = 0;
    while (source.Next(frame) == perception::FrameStatus::kFrame) ++frames;
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    Report(state, DatasetSeconds(), wall_s, CpuSeconds() - cpu0);
    state.counters["frames"] = static_cast<double>(frames);
  }
}

// The same files through cv::imread, the reference the direct PNG path (datasets/grey_image.h)
// is measured against in the same run.
void BM_DatasetDecodeOpenCv(benchmark::State& state) {
  const fs::path& dataset = Dataset();
  std::vector<fs::path> files;
  for (const char* camera : {"cam0", "cam1"}) {
    for (const auto& entry : fs::directory_iterator(dataset / "mav0" / camera / "data")) files.push_back(entry.path());
  }
  for (auto _ : state) {
    const double cpu0 = CpuSeconds();
    const auto wall0 = std::chrono::steady_clock::now();
    for (const fs::path& file : files) benchmark::DoNotOptimize(cv::imread(file.string(), cv::IMREAD_GRAYSCALE).data);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    Report(state, DatasetSeconds(), wall_s, CpuSeconds() - cpu0);
    state.counters["frames"] = static_cast<double>(files.size() / 2);
  }
}

enum class Video { kNone, kMpeg4, kH264 };

void BM_DatasetRun(benchmark::State& state, Video video) {
  const fs::path& dataset = Dataset();
  app::RunOptions o;
  o.source = app::SourceKind::kDataset;
  o.input = dataset.string();
  o.out = (fs::path(POINTGUARD_BINARY_DIR) / "bench-data" / "run").string();
  o.no_dds = true;
  o.video = video != Video::kNone;
  o.video_codec = video == Video::kH264 ? app::VideoCodec::kH264 : app::VideoCodec::kMpeg4;
  for (auto _ : state) {
    const double cpu0 = CpuSeconds();
    const auto wall0 = std::chrono::steady_clock::now();
    std::ostringstream console;
    const nlohmann::json summary = app::RunPipeline(o, console);
    const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    Report(state, summary["run_s"].get<double>(), wall_s, CpuSeconds() - cpu0);
    state.counters["perception_ms"] = summary["perception"]["processing_ms"]["median"].get<double>();
    state.counters["frames"] = summary["frames"].get<double>();
  }
}

// The goal's row and its reference run three times each and report medians: a VM's host can
// slow one run by a quarter.
BENCHMARK(BM_DatasetDecodeOpenCv)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK(BM_DatasetDecodeOnly)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_DatasetRun, no_video, Video::kNone)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_DatasetRun, video_mpeg4, Video::kMpeg4)->Iterations(1)->Repetitions(3)->ReportAggregatesOnly(true)->Unit(benchmark::kSecond)->UseRealTime();
BENCHMARK_CAPTURE(BM_DatasetRun, video_h264, Video::kH264)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  app::ConfigureSteadyStateAllocator();  // as the pointguard executable does
  // One core: the one this process starts on.
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(sched_getcpu(), &one);
  const bool pinned = sched_setaffinity(0, sizeof(one), &one) == 0;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  std::printf("pipeline bench: %s; dataset %s (%.0f s, 640x480, 10 Hz); goal: rt_factor >= 10\n",
              pinned ? "pinned to one core" : "NOT pinned (sched_setaffinity failed)", Dataset().c_str(), DatasetSeconds());
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
