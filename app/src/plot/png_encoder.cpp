#include "pointguard/app/plot/png_encoder.h"

#include <libdeflate.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <stdexcept>

namespace pointguard::app {
namespace {

constexpr int kDeflateLevel = 6;

void PutBigEndian32(std::vector<std::uint8_t>& out, std::uint32_t value) {
  for (int shift = 24; shift >= 0; shift -= 8) out.push_back(static_cast<std::uint8_t>(value >> shift));
}

// Length, type, data, and the CRC-32 of type and data.
void PutChunk(std::vector<std::uint8_t>& out, const char (&type)[5], const std::uint8_t* data, std::size_t size) {
  PutBigEndian32(out, static_cast<std::uint32_t>(size));
  const std::size_t type_at = out.size();
  out.insert(out.end(), type, type + 4);
  if (size > 0) out.insert(out.end(), data, data + size);
  PutBigEndian32(out, libdeflate_crc32(0, out.data() + type_at, 4 + size));
}

}  // namespace

std::vector<std::uint8_t> EncodeBgrPng(const cv::Mat& bgr) {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("EncodeBgrPng: the image must be a non-empty 8-bit BGR image (CV_8UC3)");
  }
  const int width = bgr.cols, height = bgr.rows;
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(width);
  // The filtered scanlines: a filter byte, then the row's RGB bytes filtered by it.
  std::vector<std::uint8_t> raw((row_bytes + 1) * static_cast<std::size_t>(height));
  std::vector<std::uint8_t> previous(row_bytes, 0), current(row_bytes);
  // |filtered byte| read as a signed byte, branch-free so the cost loop vectorises.
  const auto magnitude = [](std::uint8_t v) { return static_cast<unsigned>(std::abs(static_cast<int>(static_cast<std::int8_t>(v)))); };
  for (int y = 0; y < height; ++y) {
    const std::uint8_t* in = bgr.ptr<std::uint8_t>(y);
    std::uint8_t* row = current.data();
    const std::uint8_t* up = previous.data();
    for (std::size_t i = 0; i < row_bytes; i += 3) {
      row[i] = in[i + 2];
      row[i + 1] = in[i + 1];
      row[i + 2] = in[i];
    }
    unsigned none = 0, sub = 0, vertical = 0;
    for (std::size_t i = 0; i < 3; ++i) {
      none += magnitude(row[i]);
      sub += magnitude(row[i]);
      vertical += magnitude(static_cast<std::uint8_t>(row[i] - up[i]));
    }
    for (std::size_t i = 3; i < row_bytes; ++i) {
      none += magnitude(row[i]);
      sub += magnitude(static_cast<std::uint8_t>(row[i] - row[i - 3]));
      vertical += magnitude(static_cast<std::uint8_t>(row[i] - up[i]));
    }
    std::uint8_t* out = raw.data() + static_cast<std::size_t>(y) * (row_bytes + 1);
    std::uint8_t* filtered = out + 1;
    if (none <= sub && none <= vertical) {
      out[0] = 0;  // PNG filter type None
      std::copy(row, row + row_bytes, filtered);
    } else if (sub <= vertical) {
      out[0] = 1;  // Sub
      std::copy(row, row + 3, filtered);
      for (std::size_t i = 3; i < row_bytes; ++i) filtered[i] = static_cast<std::uint8_t>(row[i] - row[i - 3]);
    } else {
      out[0] = 2;  // Up
      for (std::size_t i = 0; i < row_bytes; ++i) filtered[i] = static_cast<std::uint8_t>(row[i] - up[i]);
    }
    previous.swap(current);
  }

  const std::unique_ptr<libdeflate_compressor, decltype(&libdeflate_free_compressor)> compressor(
      libdeflate_alloc_compressor(kDeflateLevel), &libdeflate_free_compressor);
  if (!compressor) throw std::runtime_error("EncodeBgrPng: libdeflate_alloc_compressor failed");
  std::vector<std::uint8_t> zlib(libdeflate_zlib_compress_bound(compressor.get(), raw.size()));
  const std::size_t zlib_size = libdeflate_zlib_compress(compressor.get(), raw.data(), raw.size(), zlib.data(), zlib.size());
  if (zlib_size == 0) throw std::runtime_error("EncodeBgrPng: libdeflate_zlib_compress failed");

  std::vector<std::uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  png.reserve(png.size() + zlib_size + 64);
  std::vector<std::uint8_t> header;
  PutBigEndian32(header, static_cast<std::uint32_t>(width));
  PutBigEndian32(header, static_cast<std::uint32_t>(height));
  header.insert(header.end(), {8, 2, 0, 0, 0});  // 8 bits, truecolour, deflate, adaptive filters, no interlace
  PutChunk(png, "IHDR", header.data(), header.size());
  PutChunk(png, "IDAT", zlib.data(), zlib_size);
  PutChunk(png, "IEND", nullptr, 0);
  return png;
}

}  // namespace pointguard::app
