// Synthetic stereo generation speed (goal: >= 30 stereo frames/s at 640x480 on one core).
// Side by side: rendering alone per scenario and anti-aliasing level, and the whole
// generate step (render + PNG encoding + csv rows) as `pointguard generate` runs it.
// OpenCV is held to one thread so the numbers are single-core; frames/s are per CPU second
// (equal to wall time on an idle machine, and still one core's rate on a busy one).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>

#include <opencv2/core/utility.hpp>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/datasets/euroc_dataset.h"

namespace {

using pointguard::app::GenerateOptions;
using pointguard::app::SyntheticSequence;

GenerateOptions Options(const std::string& scenario, double noise) {
  GenerateOptions options;
  options.scenario = scenario;
  options.duration_s = 10;
  options.noise_sigma = noise;
  options.robot_model = std::filesystem::path(POINTGUARD_SOURCE_DIR) / "robot_sim" / "models" / "humanoid.yaml";
  return options;
}

// Arguments: scenario index (TargetMotion::Names order), sensor noise [grey levels].
const std::vector<std::string> kScenarios = {"arc", "static", "random_walk", "fast", "occluded"};

void BM_RenderStereo640x480(benchmark::State& state) {
  const std::string scenario = kScenarios[static_cast<std::size_t>(state.range(0))];
  SyntheticSequence sequence(Options(scenario, static_cast<double>(state.range(1))));
  std::size_t k = 0;
  for (auto _ : state) {
    SyntheticSequence::Frame frame = sequence.Render(k++ % sequence.size());
    benchmark::DoNotOptimize(frame.view.left.image.data);
  }
  state.SetLabel(scenario + (state.range(1) > 0 ? " noise" : " clean"));
  state.counters["stereo_frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderStereo640x480)
    ->ArgsProduct({{0, 1, 2, 3, 4}, {0}})
    ->Args({0, 2})
    ->Unit(benchmark::kMillisecond);

void BM_GenerateStereoFrame640x480(benchmark::State& state) {
  const std::string scenario = kScenarios[static_cast<std::size_t>(state.range(0))];
  SyntheticSequence sequence(Options(scenario, 2.0));
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("pg_renderer_bench_" + std::to_string(::getpid()));
  {
    pointguard::datasets::EurocWriter writer(dir, sequence.rig(), sequence.targets());
    std::size_t k = 0;
    for (auto _ : state) {
      SyntheticSequence::Frame frame = sequence.Render(k % sequence.size());
      writer.Write(sequence.TimestampNs(k), frame.view.left.image, frame.view.right.image);
      for (std::size_t i = 0; i < 2; ++i) {
        writer.WriteTruth({sequence.TimestampNs(k), static_cast<int>(i), frame.X_BT[i].translation()});
      }
      ++k;
    }
  }
  std::filesystem::remove_all(dir);
  state.SetLabel(scenario + " noise, render + write");
  state.counters["stereo_frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                             benchmark::Counter::kIsRate);
}
BENCHMARK(BM_GenerateStereoFrame640x480)->Arg(0)->Arg(4)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  cv::setNumThreads(1);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
