// The run plots' costs, side by side in one run, on a figure shaped like a 60 s run's Fig. 7
// (three panels of 12000 points each):
//   render          RenderFigure (dense series thinned per pixel column before drawing)
//   png_opencv_l6   cv::imencode at zlib level 6 with libpng's adaptive filters, for reference
//   png_pointguard  EncodeBgrPng: None/Sub/Up per row, libdeflate level 6 (WritePng's encoder)
// The counter `bytes` is the encoded size.
#include <benchmark/benchmark.h>

#include <cmath>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/app/plot/figure.h"
#include "pointguard/app/plot/png_encoder.h"

namespace {

using namespace pointguard::app;

Figure RunLikeFigure() {
  std::vector<double> t(12000), force(12000), d(12000), blend(12000);
  for (std::size_t i = 0; i < t.size(); ++i) {
    t[i] = 0.005 * static_cast<double>(i);
    d[i] = 20.0 + 4.0 * std::sin(0.3 * t[i]) + 0.3 * std::sin(37.0 * t[i]);
    force[i] = 0.2 + 0.01 * std::sin(2.1 * t[i]) + 0.004 * std::sin(51.0 * t[i]);
    blend[i] = 0.66 + 0.02 * std::sin(1.3 * t[i]);
  }
  Figure figure{.title = "bench", .x_label = "t [s]"};
  for (const auto* y : {&force, &d, &blend}) {
    Panel panel{.y_label = "y"};
    panel.series.push_back({.label = "series", .x = t, .y = *y, .color = kBlue});
    figure.panels.push_back(std::move(panel));
  }
  return figure;
}

void BM_Render(benchmark::State& state) {
  const Figure figure = RunLikeFigure();
  for (auto _ : state) benchmark::DoNotOptimize(RenderFigure(figure).data);
}

void BM_PngOpenCvLevel6(benchmark::State& state) {
  const cv::Mat image = RenderFigure(RunLikeFigure());
  std::vector<std::uint8_t> png;
  for (auto _ : state) {
    cv::imencode(".png", image, png, {cv::IMWRITE_PNG_COMPRESSION, 6});
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["bytes"] = static_cast<double>(png.size());
}

void BM_PngPointguard(benchmark::State& state) {
  const cv::Mat image = RenderFigure(RunLikeFigure());
  std::vector<std::uint8_t> png;
  for (auto _ : state) {
    png = EncodeBgrPng(image);
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["bytes"] = static_cast<double>(png.size());
}

BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PngOpenCvLevel6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PngPointguard)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
