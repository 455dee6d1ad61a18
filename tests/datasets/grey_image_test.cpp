// ReadGreyImage against OpenCV (libpng): differential tests on PNGs built here with every
// filter type, on the real PNGs of ViSP's image set, and on the files the direct path must
// leave to cv::imread (colour, 16-bit, JPEG, damaged).
#include "pointguard/datasets/grey_image.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include <libdeflate.h>
#include <opencv2/imgcodecs.hpp>

#include "support/scratch_dir.h"

namespace pointguard::datasets {
namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

void Put32(Bytes& out, std::uint32_t v) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(v >> shift));
}

void PutChunk(Bytes& out, const char* type, const Bytes& data) {
  Put32(out, static_cast<std::uint32_t>(data.size()));
  Bytes typed(type, type + 4);
  typed.insert(typed.end(), data.begin(), data.end());
  out.insert(out.end(), typed.begin(), typed.end());
  Put32(out, static_cast<std::uint32_t>(libdeflate_crc32(0, typed.data(), typed.size())));
}

int Paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  if (pa <= pb && pa <= pc) return a;
  return pb <= pc ? b : c;
}

// An 8-bit greyscale PNG of `pixels` whose row y uses filter filter_of(y), straight from the
// specification, with the IDAT split into `idat_size` chunks and a tEXt chunk before them.
template <typename FilterOf>
Bytes EncodePng(const cv::Mat& pixels, FilterOf filter_of, int level, std::size_t idat_size) {
  const int w = pixels.cols, h = pixels.rows;
  Bytes filtered;
  for (int y = 0; y < h; ++y) {
    const int type = filter_of(y);
    filtered.push_back(static_cast<std::uint8_t>(type));
    for (int x = 0; x < w; ++x) {
      const int v = pixels.at<std::uint8_t>(y, x);
      const int a = x > 0 ? pixels.at<std::uint8_t>(y, x - 1) : 0;
      const int b = y > 0 ? pixels.at<std::uint8_t>(y - 1, x) : 0;
      const int c = x > 0 && y > 0 ? pixels.at<std::uint8_t>(y - 1, x - 1) : 0;
      const int predictor = type == 0 ? 0 : type == 1 ? a : type == 2 ? b : type == 3 ? (a + b) / 2 : Paeth(a, b, c);
      filtered.push_back(static_cast<std::uint8_t>((v - predictor) & 0xff));
    }
  }
  libdeflate_compressor* compressor = libdeflate_alloc_compressor(level);
  Bytes zlib(libdeflate_zlib_compress_bound(compressor, filtered.size()));
  zlib.resize(libdeflate_zlib_compress(compressor, filtered.data(), filtered.size(), zlib.data(), zlib.size()));
  libdeflate_free_compressor(compressor);

  Bytes png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  Bytes header;
  Put32(header, static_cast<std::uint32_t>(w));
  Put32(header, static_cast<std::uint32_t>(h));
  header.insert(header.end(), {8, 0, 0, 0, 0});
  PutChunk(png, "IHDR", header);
  const std::string text("Software\0pointguard test", 24);  // keyword NUL text
  PutChunk(png, "tEXt", Bytes(text.begin(), text.end()));
  for (std::size_t at = 0; at < zlib.size(); at += idat_size) {
    PutChunk(png, "IDAT", Bytes(zlib.begin() + static_cast<long>(at),
                                zlib.begin() + static_cast<long>(std::min(zlib.size(), at + idat_size))));
  }
  PutChunk(png, "IEND", {});
  return png;
}

void WriteBytes(const fs::path& path, const Bytes& bytes) {
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()),
                                              static_cast<std::streamsize>(bytes.size()));
}

cv::Mat Noise(int rows, int cols, unsigned seed) {
  std::mt19937 rng(seed);
  cv::Mat m(rows, cols, CV_8UC1);
  // Smooth ramps plus noise, so that every predictor has something to predict.
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols; ++x) m.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(x * 3 + y * 5 + rng() % 24);
  }
  return m;
}

// Both decoders give the same result: both fail, or equal pixels.
void ExpectSameAsOpenCv(const fs::path& path) {
  cv::Mat ours;
  const bool ok = ReadGreyImage(path, ours);
  const cv::Mat reference = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  ASSERT_EQ(ok, !reference.empty()) << path;
  if (!ok) {
    EXPECT_TRUE(ours.empty()) << path;
    return;
  }
  ASSERT_EQ(ours.type(), CV_8UC1) << path;
  ASSERT_EQ(ours.size(), reference.size()) << path;
  EXPECT_EQ(cv::norm(ours, reference, cv::NORM_INF), 0.0) << path << ": pixels differ from cv::imread";
}

TEST(GreyImage, MatchesOpenCvOnEveryFilterTypeSizeAndChunking) {
  const testing::ScratchDir dir;
  int files = 0;
  // Sizes at the edges of the four-row Paeth path (width 4, 4 and 9 rows), of the eight-row
  // wavefront (width 8; 14 and 15, one column short of and just at a vector step; 8, 9 and 17
  // rows) and past them.
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(2, 7), cv::Size(7, 3), cv::Size(4, 4), cv::Size(4, 9),
                              cv::Size(8, 8), cv::Size(14, 9), cv::Size(15, 17), cv::Size(23, 16), cv::Size(64, 48),
                              cv::Size(641, 33)}) {
    // 5: rows cycle through all five; 6: runs of five Paeth rows between Sub rows, so the
    // four-row groups start off the multiples of four and leave single Paeth rows behind;
    // 7: runs of thirteen, eight rows at once, then four, then one.
    for (int filter = 0; filter <= 7; ++filter) {
      for (const int level : {0, 6, 12}) {
        const cv::Mat pixels = Noise(size.height, size.width, static_cast<unsigned>(files));
        const auto filter_of = [filter](int y) {
          if (filter == 5) return y % 5;
          if (filter == 6) return y % 6 == 0 ? 1 : 4;
          if (filter == 7) return y % 14 == 0 ? 1 : 4;
          return filter;
        };
        const fs::path path = dir.path() / ("f" + std::to_string(files++) + ".png");
        WriteBytes(path, EncodePng(pixels, filter_of, level, 97));
        ExpectSameAsOpenCv(path);
        cv::Mat ours;
        ASSERT_TRUE(ReadGreyImage(path, ours));
        EXPECT_EQ(cv::norm(ours, pixels, cv::NORM_INF), 0.0) << path << ": not the encoded pixels";
      }
    }
  }
}

TEST(GreyImage, MatchesOpenCvOnItsOwnPngsAtEveryCompressionLevel) {
  const testing::ScratchDir dir;
  const cv::Mat pixels = Noise(480, 640, 7);
  for (int level = 0; level <= 9; ++level) {
    const fs::path path = dir.path() / ("level" + std::to_string(level) + ".png");
    ASSERT_TRUE(cv::imwrite(path.string(), pixels, {cv::IMWRITE_PNG_COMPRESSION, level}));
    ExpectSameAsOpenCv(path);
  }
}

TEST(GreyImage, MatchesOpenCvOnEveryPngOfViSPsImageSet) {
  const fs::path root = "/usr/share/visp-images-data/ViSP-images";
  if (!fs::exists(root)) GTEST_SKIP() << root << " missing (Debian package visp-images-data; make deps installs it)";
  int files = 0;
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.path().extension() != ".png") continue;
    ExpectSameAsOpenCv(entry.path());
    ++files;
  }
  EXPECT_GT(files, 20) << "expected ViSP's PNGs (grey and colour, from OpenCV and PIL)";
}

TEST(GreyImage, LeavesColourDeepAndJpegFilesToOpenCv) {
  const testing::ScratchDir dir;
  const cv::Mat grey = Noise(40, 50, 3);
  cv::Mat colour;
  cv::merge(std::vector<cv::Mat>{grey, 255 - grey, grey / 2}, colour);
  cv::Mat deep;
  grey.convertTo(deep, CV_16U, 257.0);
  ASSERT_TRUE(cv::imwrite((dir.path() / "colour.png").string(), colour));
  ASSERT_TRUE(cv::imwrite((dir.path() / "deep.png").string(), deep));
  ASSERT_TRUE(cv::imwrite((dir.path() / "grey.jpg").string(), grey));
  for (const char* name : {"colour.png", "deep.png", "grey.jpg"}) ExpectSameAsOpenCv(dir.path() / name);
  const fs::path chessboard = "/usr/share/doc/opencv-doc/examples/data/left01.jpg";
  if (fs::exists(chessboard)) ExpectSameAsOpenCv(chessboard);
}

TEST(GreyImage, DamagedFilesDecodeAsOpenCvDecodesThemAndMissingFilesFail) {
  const testing::ScratchDir dir;
  const Bytes good = EncodePng(Noise(30, 40, 5), [](int y) { return y % 5; }, 6, 1 << 20);
  Bytes flipped = good;
  flipped[good.size() / 2] ^= 0x10;  // inside the IDAT data: its CRC no longer matches
  WriteBytes(dir.path() / "flipped.png", flipped);
  WriteBytes(dir.path() / "truncated.png", Bytes(good.begin(), good.begin() + static_cast<long>(good.size() / 2)));
  WriteBytes(dir.path() / "empty.png", {});
  for (const char* name : {"flipped.png", "truncated.png", "empty.png"}) ExpectSameAsOpenCv(dir.path() / name);

  cv::Mat image(4, 4, CV_8UC1, cv::Scalar(9));
  EXPECT_FALSE(ReadGreyImage(dir.path() / "does_not_exist.png", image));
  EXPECT_TRUE(image.empty());
}

// fuzz.png_decode's finding: a tEXt chunk claiming 2 GB in a 120-byte file, which libpng
// (through OpenCV) allocated and zeroed before it found the end. It is refused, as OpenCV
// refuses it in the end.
TEST(GreyImage, AChunkClaimingMoreThanTheFileHoldsIsRefused) {
  const testing::ScratchDir dir;
  Bytes png = EncodePng(Noise(4, 5, 3), [](int) { return 0; }, 6, 1 << 20);
  const Bytes text = {0x78, 0x00, 0x00, 0x13, 't', 'E', 'X', 't', 'S', 'o', 'f', 't'};
  png.insert(png.begin() + 8 + 25, text.begin(), text.end());  // after IHDR
  WriteBytes(dir.path() / "claims_2gb.png", png);
  cv::Mat image(4, 4, CV_8UC1, cv::Scalar(9));
  EXPECT_FALSE(ReadGreyImage(dir.path() / "claims_2gb.png", image));
  EXPECT_TRUE(image.empty());
}

TEST(GreyImage, DecodesIntoTheCallersBufferUnlessItIsShared) {
  const testing::ScratchDir dir;
  const fs::path a = dir.path() / "a.png", b = dir.path() / "b.png";
  WriteBytes(a, EncodePng(Noise(48, 64, 1), [](int) { return 4; }, 6, 8192));
  WriteBytes(b, EncodePng(Noise(48, 64, 2), [](int) { return 1; }, 6, 8192));
  cv::Mat image;
  ASSERT_TRUE(ReadGreyImage(a, image));
  const std::uint8_t* buffer = image.data;
  ASSERT_TRUE(ReadGreyImage(b, image));
  EXPECT_EQ(image.data, buffer) << "a sole owner of the right size should be decoded into";
  EXPECT_EQ(cv::norm(image, cv::imread(b.string(), cv::IMREAD_GRAYSCALE), cv::NORM_INF), 0.0);

  const cv::Mat kept = image;  // e.g. a frame a video writer still holds
  ASSERT_TRUE(ReadGreyImage(a, image));
  EXPECT_NE(image.data, kept.data) << "a shared buffer must not be overwritten";
  EXPECT_EQ(cv::norm(kept, cv::imread(b.string(), cv::IMREAD_GRAYSCALE), cv::NORM_INF), 0.0);
}

// A small file whose header claims 60000x60000 (OpenCV throws for it) or 30000x30000 (900 MB
// for our path before the data was looked at): unreadable, no exception, no huge allocation.
Bytes HugeHeaderPng(std::uint32_t width, std::uint32_t height) {
  const Bytes small = EncodePng(Noise(8, 8, 3), [](int) { return 0; }, 6, 1 << 20);
  Bytes png(small.begin(), small.begin() + 8);
  Bytes header;
  Put32(header, width);
  Put32(header, height);
  header.insert(header.end(), {8, 0, 0, 0, 0});
  PutChunk(png, "IHDR", header);
  PutChunk(png, "IDAT", Bytes(small.end() - 12 - 100, small.end() - 12));  // some bytes, not the pixels
  PutChunk(png, "IEND", {});
  return png;
}

TEST(GreyImage, AHeaderClaimingAHugeImageIsUnreadableWithoutAnException) {
  const testing::ScratchDir dir;
  for (const std::uint32_t side : {60000u, 30000u}) {
    const Bytes png = HugeHeaderPng(side, side);
    cv::Mat image;
    EXPECT_NO_THROW(EXPECT_FALSE(DecodeGreyImage(png, image)) << side);
    EXPECT_TRUE(image.empty());
    const fs::path path = dir.path() / ("huge" + std::to_string(side) + ".png");
    WriteBytes(path, png);
    EXPECT_NO_THROW(EXPECT_FALSE(ReadGreyImage(path, image)) << side);
  }
}

TEST(GreyImage, DecodeFromMemoryMatchesTheFile) {
  const testing::ScratchDir dir;
  const Bytes png = EncodePng(Noise(30, 40, 7), [](int y) { return y % 5; }, 6, 100);
  WriteBytes(dir.path() / "a.png", png);
  cv::Mat from_memory, from_file;
  ASSERT_TRUE(DecodeGreyImage(png, from_memory));
  ASSERT_TRUE(ReadGreyImage(dir.path() / "a.png", from_file));
  EXPECT_EQ(cv::norm(from_memory, from_file, cv::NORM_INF), 0.0);
  EXPECT_FALSE(DecodeGreyImage({}, from_memory)) << "no bytes";
}

}  // namespace
}  // namespace pointguard::datasets
