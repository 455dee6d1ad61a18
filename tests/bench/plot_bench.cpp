// The run plots' costs, side by side in one run, on a figure shaped like a 60 s run's Fig. 7
// (three panels of 12000 points each):
//   render          RenderFigure (dense series thinned per pixel column before drawing)
//   png_opencv_l6   cv::imencode at zlib level 6 with libpng's adaptive filters (WritePng's encoder)
//   png_libspng_l6  libspng's encoder at zlib level 6 with its default filter choice, from the
//                   BGR image (the RGB conversion is part of its cost, as it would be in WritePng)
// The counter `bytes` is the encoded size.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <spng.h>

#include "pointguard/app/plot/figure.h"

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

void BM_PngLibspngLevel6(benchmark::State& state) {
  const cv::Mat image = RenderFigure(RunLikeFigure());
  cv::Mat rgb;
  std::size_t bytes = 0;
  for (auto _ : state) {
    cv::cvtColor(image, rgb, cv::COLOR_BGR2RGB);
    spng_ctx* ctx = spng_ctx_new(SPNG_CTX_ENCODER);
    spng_set_option(ctx, SPNG_ENCODE_TO_BUFFER, 1);
    spng_set_option(ctx, SPNG_IMG_COMPRESSION_LEVEL, 6);
    spng_ihdr ihdr{};
    ihdr.width = static_cast<std::uint32_t>(rgb.cols);
    ihdr.height = static_cast<std::uint32_t>(rgb.rows);
    ihdr.bit_depth = 8;
    ihdr.color_type = SPNG_COLOR_TYPE_TRUECOLOR;
    spng_set_ihdr(ctx, &ihdr);
    int error = spng_encode_image(ctx, rgb.data, rgb.total() * rgb.elemSize(), SPNG_FMT_PNG, SPNG_ENCODE_FINALIZE);
    void* png = error == 0 ? spng_get_png_buffer(ctx, &bytes, &error) : nullptr;
    if (png == nullptr) state.SkipWithError(spng_strerror(error));
    benchmark::DoNotOptimize(png);
    std::free(png);
    spng_ctx_free(ctx);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

BENCHMARK(BM_Render)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PngOpenCvLevel6)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_PngLibspngLevel6)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
