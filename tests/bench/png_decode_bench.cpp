// The PNG decision (issue 20): the dataset reader's own 8-bit grey decoder
// (datasets/grey_image.h) against libspng, libpng and OpenCV, side by side in one run, on the
// PNGs of a generated dataset held in memory (decoding only, no file reads). Counter
// images_per_s: images decoded per second of wall time. The dataset is `generate arc`
// 640x480 at 10 Hz (the camera images `track` decodes), POINTGUARD_BENCH_PNG_SECONDS long
// (default 10: 200 images).
#include <benchmark/benchmark.h>

#include <png.h>
#include <spng.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "pointguard/app/generate/dataset_generator.h"
#include "pointguard/datasets/grey_image.h"

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

const std::vector<Bytes>& Images() {
  static const std::vector<Bytes> images = [] {
    const char* env = std::getenv("POINTGUARD_BENCH_PNG_SECONDS");
    const int seconds = env != nullptr && std::atoi(env) > 0 ? std::atoi(env) : 10;
    const fs::path dir = fs::path(POINTGUARD_BINARY_DIR) / "bench-data" / ("arc-640x480-png-" + std::to_string(seconds) + "s");
    if (!fs::exists(dir / "mav0" / "cam1" / "data.csv")) {
      std::fprintf(stderr, "generating %s (once)...\n", dir.c_str());
      pointguard::app::GenerateOptions g;
      g.scenario = "arc";
      g.out = dir;
      g.duration_s = seconds;
      pointguard::app::GenerateDataset(g);
    }
    std::vector<Bytes> all;
    for (const char* camera : {"cam0", "cam1"}) {
      for (const auto& entry : fs::directory_iterator(dir / "mav0" / camera / "data")) {
        std::ifstream in(entry.path(), std::ios::binary);
        all.emplace_back(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
      }
    }
    return all;
  }();
  return images;
}

template <typename Decode>
void Run(benchmark::State& state, Decode decode) {
  const std::vector<Bytes>& images = Images();
  cv::Mat image(480, 640, CV_8UC1);
  std::size_t decoded = 0;
  for (auto _ : state) {
    for (const Bytes& png : images) {
      if (!decode(png, image)) state.SkipWithError("decode failed");
      benchmark::DoNotOptimize(image.data);
      ++decoded;
    }
  }
  state.counters["images_per_s"] = benchmark::Counter(static_cast<double>(decoded), benchmark::Counter::kIsRate);
}

void BM_PngPointguard(benchmark::State& state) {
  Run(state, [](const Bytes& png, cv::Mat& image) { return pointguard::datasets::DecodeGreyImage(png, image); });
}

// libspng into the same buffer, 8-bit grey as stored (SPNG_FMT_RAW is the file's own samples).
void BM_PngLibspng(benchmark::State& state) {
  Run(state, [](const Bytes& png, cv::Mat& image) {
    spng_ctx* ctx = spng_ctx_new(0);
    bool ok = spng_set_png_buffer(ctx, png.data(), png.size()) == 0;
    std::size_t size = 0;
    ok = ok && spng_decoded_image_size(ctx, SPNG_FMT_RAW, &size) == 0 && size == image.total();
    ok = ok && spng_decode_image(ctx, image.data, size, SPNG_FMT_RAW, 0) == 0;
    spng_ctx_free(ctx);
    return ok;
  });
}

// libpng's simplified API, grey 8-bit.
void BM_PngLibpng(benchmark::State& state) {
  Run(state, [](const Bytes& png, cv::Mat& image) {
    png_image header{};
    header.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&header, png.data(), png.size())) return false;
    header.format = PNG_FORMAT_GRAY;
    const bool ok = PNG_IMAGE_SIZE(header) == image.total() &&
                    png_image_finish_read(&header, nullptr, image.data, 0, nullptr) != 0;
    png_image_free(&header);
    return ok;
  });
}

void BM_PngOpenCv(benchmark::State& state) {
  Run(state, [](const Bytes& png, cv::Mat& image) {
    image = cv::imdecode(cv::Mat(1, static_cast<int>(png.size()), CV_8UC1, const_cast<std::uint8_t*>(png.data())),
                         cv::IMREAD_GRAYSCALE);
    return !image.empty();
  });
}

BENCHMARK(BM_PngPointguard)->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_PngLibspng)->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_PngLibpng)->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);
BENCHMARK(BM_PngOpenCv)->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);

}  // namespace

BENCHMARK_MAIN();
