// Perception benchmarks on 640x480 stereo pairs of the default synthetic rig, one core:
//   - full-frame mode: both images searched, refined, matched, fitted, tracked; goal median <= 20 ms;
//   - ROI mode: windows around the tracked targets (a full frame every 10th); goal median <= 4 ms;
//   - `track` on a 600-frame dataset (60 s at 10 Hz) including PNG decoding; goal >= 10x real time;
//   - `track` on the step_away set (752x480, EuRoC's intrinsics, a 7 cm pair from 1 m to 3 m),
//     goal >= 10x real time, beside plain libapriltag on its whole images at quad_decimate 1
//     and 2 (per stereo frame), the search the range policy avoids doing every frame.
// Per-frame medians and p99 are measured by the benchmark itself (Google Benchmark reports
// means) in thread CPU time, which is what one core spends whatever else the machine runs,
// and printed side by side at the end (wall-clock medians beside them).
#include <benchmark/benchmark.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/calibration/apriltag_detector.h"
#include "pointguard/datasets/euroc_dataset.h"
#include "pointguard/perception/target_perception.h"
#include "pointguard/perception/track_run.h"

namespace {

namespace perception = pointguard::perception;
using Clock = std::chrono::steady_clock;

struct Frames {
  pointguard::calibration::StereoRig rig;
  pointguard::datasets::TargetsDescription targets;
  std::vector<pointguard::datasets::StereoFrame> frames;
};

// 30 frames (3 s) of the `arc` scenario, rendered once.
const Frames& BenchFrames() {
  static const Frames frames = [] {
    pointguard::app::GenerateOptions options;
    options.scenario = "arc";
    options.duration_s = 3;
    options.noise_sigma = 1;
    pointguard::app::SyntheticSequence sequence(options);
    Frames f;
    f.rig = sequence.rig();
    f.targets = sequence.targets();
    for (std::size_t k = 0; k < sequence.size(); ++k) {
      auto rendered = sequence.Render(k);
      pointguard::datasets::StereoFrame frame;
      frame.t_ns = rendered.t_ns;
      frame.index = k;
      frame.left = rendered.view.left.image;
      frame.right = rendered.view.right.image;
      f.frames.push_back(frame);
    }
    return f;
  }();
  return frames;
}

std::map<std::string, std::pair<double, double>> g_results;  // name -> (median ms, p99 ms)
std::map<std::string, double> g_wall_medians;                 // name -> wall median ms

double ThreadCpuMs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e3 * static_cast<double>(ts.tv_sec) + 1e-6 * static_cast<double>(ts.tv_nsec);
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void RunPerception(benchmark::State& state, bool roi) {
  const Frames& data = BenchFrames();
  perception::TargetPerceptionSettings settings;
  settings.roi_tracking = roi;
  perception::TargetPerception pipeline(data.rig, data.targets, settings);
  // Play the sequence forwards and backwards (continuous motion), with time always increasing.
  const std::size_t n = data.frames.size();
  std::size_t k = 0;
  std::int64_t t_ns = 0;
  std::vector<double> ms, wall_ms;
  std::size_t roi_frames = 0, triangulated = 0;
  for (auto _ : state) {
    const std::size_t phase = k % (2 * n - 2);
    pointguard::datasets::StereoFrame frame = data.frames[phase < n ? phase : 2 * n - 2 - phase];
    frame.t_ns = (t_ns += 100'000'000);
    frame.index = k++;
    const Clock::time_point start = Clock::now();
    const double cpu_start = ThreadCpuMs();
    const perception::PerceptionFrame& result = pipeline.Process(frame);
    ms.push_back(ThreadCpuMs() - cpu_start);
    wall_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    benchmark::DoNotOptimize(result.targets.data());
    if (!result.detection.full_frame) ++roi_frames;
    for (const auto& s : result.detection.sightings) {
      if (s.status == perception::SightingStatus::kTriangulated) ++triangulated;
    }
  }
  const double median = Percentile(ms, 0.5), p99 = Percentile(ms, 0.99);
  state.counters["median_cpu_ms"] = median;
  state.counters["median_wall_ms"] = Percentile(wall_ms, 0.5);
  state.counters["p99_cpu_ms"] = p99;
  state.counters["roi_share"] = static_cast<double>(roi_frames) / static_cast<double>(ms.size());
  state.counters["sightings_per_frame"] = static_cast<double>(triangulated) / static_cast<double>(ms.size());
  g_results[roi ? "roi" : "full"] = {median, p99};
  g_wall_medians[roi ? "roi" : "full"] = Percentile(wall_ms, 0.5);
}

void BM_StereoFullFrame(benchmark::State& state) { RunPerception(state, false); }
void BM_StereoRoi(benchmark::State& state) { RunPerception(state, true); }
BENCHMARK(BM_StereoFullFrame)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_StereoRoi)->Unit(benchmark::kMillisecond)->MinTime(3.0);

// `track` on a 600-frame dataset, generated once into the build tree (about a minute).
void BM_TrackDataset600(benchmark::State& state) {
  const std::filesystem::path dir =
      std::filesystem::path(POINTGUARD_BINARY_DIR) / "bench-data" / "perception-arc-600";
  if (!std::filesystem::exists(dir / "mav0" / "targets0" / "data.csv")) {
    pointguard::app::GenerateOptions options;
    options.scenario = "arc";
    options.duration_s = 60;
    options.noise_sigma = 1;
    options.out = dir;
    std::fprintf(stderr, "generating %s (600 frames, once)...\n", dir.string().c_str());
    pointguard::app::GenerateDataset(options);
  }
  perception::TrackOptions options;
  options.dataset = dir;
  options.out = std::filesystem::path(POINTGUARD_BINARY_DIR) / "bench-data" / "perception-arc-600-track";
  perception::TrackSummary summary;
  double cpu_s = 0;
  for (auto _ : state) {
    std::ostringstream log;
    const double cpu_start = ThreadCpuMs();
    summary = perception::RunTrack(options, log);
    cpu_s = 1e-3 * (ThreadCpuMs() - cpu_start);
  }
  state.counters["real_time_factor_cpu"] = summary.dataset_s / cpu_s;
  state.counters["real_time_factor"] = summary.real_time_factor;
  state.counters["frames"] = static_cast<double>(summary.frames);
  state.counters["decode_ms_median"] = summary.decode_ms_median;
  state.counters["processing_ms_median"] = summary.processing_ms_median;
  g_results["track600"] = {summary.dataset_s / cpu_s, cpu_s};
  g_wall_medians["track600"] = summary.real_time_factor;
}
BENCHMARK(BM_TrackDataset600)->Unit(benchmark::kMillisecond)->Iterations(1);

// The step_away set (135 frames), generated once into the build tree.
std::filesystem::path StepAwayDataset() {
  const std::filesystem::path dir = std::filesystem::path(POINTGUARD_BINARY_DIR) / "bench-data" / "step-away-135";
  if (!std::filesystem::exists(dir / "mav0" / "targets0" / "data.csv")) {
    pointguard::app::GenerateOptions options;
    options.scenario = "step_away";
    options.duration_s = 13.5;
    options.tag_size_m = 0.07;
    options.noise_sigma = 1;
    options.rig_dir = std::filesystem::path(POINTGUARD_SOURCE_DIR) / "tests" / "data" / "euroc_mh01";
    options.out = dir;
    std::fprintf(stderr, "generating %s (135 frames, once)...\n", dir.string().c_str());
    pointguard::app::GenerateDataset(options);
  }
  return dir;
}

void BM_TrackStepAway(benchmark::State& state) {
  perception::TrackOptions options;
  options.dataset = StepAwayDataset();
  options.out = std::filesystem::path(POINTGUARD_BINARY_DIR) / "bench-data" / "step-away-135-track";
  perception::TrackSummary summary;
  std::vector<double> factors;
  for (auto _ : state) {
    std::ostringstream log;
    const double cpu_start = ThreadCpuMs();
    summary = perception::RunTrack(options, log);
    factors.push_back(summary.dataset_s / (1e-3 * (ThreadCpuMs() - cpu_start)));
  }
  const double median = Percentile(factors, 0.5);
  state.counters["real_time_factor_cpu"] = median;
  state.counters["processing_ms_median"] = summary.processing_ms_median;
  state.counters["processing_ms_p99"] = summary.processing_ms_p99;
  state.counters["full_frame_searches"] = static_cast<double>(summary.full_frame_searches);
  g_results["step_away"] = {median, summary.processing_ms_median};
  g_wall_medians["step_away"] = summary.real_time_factor;
}
BENCHMARK(BM_TrackStepAway)->Unit(benchmark::kMillisecond)->Iterations(3);

// Plain libapriltag (its defaults) on both whole images of the step_away frames.
void PlainStereo(benchmark::State& state, float quad_decimate) {
  const pointguard::datasets::EurocReader reader(StepAwayDataset());
  std::vector<pointguard::datasets::StereoFrame> frames;
  for (std::size_t k = 0; k < reader.size(); k += 9) frames.push_back(reader.Read(k));
  pointguard::calibration::AprilTagDetectorSettings settings;
  settings.quad_decimate = quad_decimate;
  pointguard::calibration::AprilTagDetector detector(settings);
  std::vector<double> ms;
  std::size_t k = 0;
  for (auto _ : state) {
    const auto& frame = frames[k++ % frames.size()];
    const double cpu_start = ThreadCpuMs();
    benchmark::DoNotOptimize(detector.Detect(frame.left).size() + detector.Detect(frame.right).size());
    ms.push_back(ThreadCpuMs() - cpu_start);
  }
  const std::string name = quad_decimate == 1.0f ? "plain_d1" : "plain_d2";
  state.counters["median_cpu_ms"] = Percentile(ms, 0.5);
  g_results[name] = {Percentile(ms, 0.5), Percentile(ms, 0.99)};
}
void BM_PlainApriltagDecimate1(benchmark::State& state) { PlainStereo(state, 1.0f); }
void BM_PlainApriltagDecimate2(benchmark::State& state) { PlainStereo(state, 2.0f); }
BENCHMARK(BM_PlainApriltagDecimate1)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_PlainApriltagDecimate2)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::printf("\nperception, 640x480 stereo, one core (per-frame medians):\n");
  if (g_results.count("full")) {
    std::printf("  full frame : median %6.2f ms, p99 %6.2f ms CPU (wall median %6.2f ms)   (goal median <= 20 ms)\n",
                g_results["full"].first, g_results["full"].second, g_wall_medians["full"]);
  }
  if (g_results.count("roi")) {
    std::printf("  ROI mode   : median %6.2f ms, p99 %6.2f ms CPU (wall median %6.2f ms)   (goal median <= 4 ms)\n",
                g_results["roi"].first, g_results["roi"].second, g_wall_medians["roi"]);
  }
  if (g_results.count("full") && g_results.count("roi")) {
    std::printf("  ROI speed-up: %.1fx\n", g_results["full"].first / g_results["roi"].first);
  }
  if (g_results.count("track600")) {
    std::printf("  track, 600 frames incl. decoding: %.1fx real time in %.1f s CPU (wall: %.1fx)   (goal >= 10x)\n",
                g_results["track600"].first, g_results["track600"].second, g_wall_medians["track600"]);
  }
  if (g_results.count("step_away")) {
    std::printf("  track, step_away 752x480 (135 frames) incl. decoding: %.1fx real time CPU, per frame median %.2f ms "
                "(wall: %.1fx)   (goal >= 10x)\n",
                g_results["step_away"].first, g_results["step_away"].second, g_wall_medians["step_away"]);
  }
  if (g_results.count("plain_d1") && g_results.count("plain_d2")) {
    std::printf("  plain libapriltag, both 752x480 images: decimate 1 median %.2f ms, decimate 2 median %.2f ms CPU\n",
                g_results["plain_d1"].first, g_results["plain_d2"].first);
  }
  return 0;
}
