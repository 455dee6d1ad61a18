#include "pointguard/datasets/grey_image.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

#include <libdeflate.h>
#include <opencv2/imgcodecs.hpp>

namespace pointguard::datasets {
namespace {

using Bytes = std::vector<std::uint8_t>;

std::uint32_t BigEndian32(const std::uint8_t* p) {
  return (std::uint32_t{p[0]} << 24) | (std::uint32_t{p[1]} << 16) | (std::uint32_t{p[2]} << 8) | std::uint32_t{p[3]};
}

bool ReadFile(const std::filesystem::path& path, Bytes& bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0 && st.st_size >= 0;
  if (ok) {
    bytes.resize(static_cast<std::size_t>(st.st_size));
    std::size_t done = 0;
    while (ok && done < bytes.size()) {
      const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
      ok = n > 0;
      if (ok) done += static_cast<std::size_t>(n);
    }
  }
  ::close(fd);
  return ok;
}

struct Scratch {
  Bytes file, idat, filtered, zero_row;
  std::unique_ptr<libdeflate_decompressor, void (*)(libdeflate_decompressor*)> inflater{
      libdeflate_alloc_decompressor(), libdeflate_free_decompressor};
};

// The Paeth predictor (ISO/IEC 15948 section 9.4): of the left a, up b and up-left c, the one
// nearest to a + b - c, ties preferring a, then b. Selects instead of branches: noise defeats
// branch prediction.
inline int PaethPixel(int filtered, int a, int b, int c) {
  const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
  int predictor = pb < pa ? b : a;
  const int nearest = pb < pa ? pb : pa;
  predictor = pc < nearest ? c : predictor;
  return (filtered + predictor) & 0xff;
}

// One row with one byte per pixel: x is its filtered bytes, up the reconstructed row above
// (zeros above the first), out the row.
void Unfilter(std::uint8_t type, const std::uint8_t* x, const std::uint8_t* up, std::uint8_t* out, std::size_t n) {
  switch (type) {
    case 0:
      std::memcpy(out, x, n);
      break;
    case 1: {
      std::uint8_t a = 0;
      for (std::size_t i = 0; i < n; ++i) out[i] = a = static_cast<std::uint8_t>(x[i] + a);
      break;
    }
    case 2:
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(x[i] + up[i]);
      break;
    case 3: {
      unsigned a = 0;
      for (std::size_t i = 0; i < n; ++i) out[i] = static_cast<std::uint8_t>(a = (x[i] + ((a + up[i]) >> 1)) & 0xffu);
      break;
    }
    default: {
      int a = 0, c = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const int b = up[i];
        a = PaethPixel(x[i], a, b, c);
        out[i] = static_cast<std::uint8_t>(a);
        c = b;
      }
      break;
    }
  }
}

// Four consecutive Paeth rows at once. Within a row every pixel waits for its left
// neighbour, so one row is a single dependency chain; row r runs r pixels behind row r - 1,
// whose pixels it needs above it, and the four chains overlap in the CPU (1.7x faster than
// row by row; noisy camera images are almost all Paeth rows). x[r], out[r]: row r's filtered
// bytes and output; up: the row above row 0. Requires n >= 4.
void UnfilterPaeth4(const std::uint8_t* const x[4], const std::uint8_t* up, std::uint8_t* const out[4], std::size_t n) {
  const std::uint8_t* const above[4] = {up, out[0], out[1], out[2]};
  const auto pixel = [&](int r, std::size_t i) {
    const int a = i > 0 ? out[r][i - 1] : 0, c = i > 0 ? above[r][i - 1] : 0;
    out[r][i] = static_cast<std::uint8_t>(PaethPixel(x[r][i], a, above[r][i], c));
  };
  for (std::size_t t = 0; t < 3; ++t) {  // the staircase in
    for (std::size_t r = 0; r <= t; ++r) pixel(static_cast<int>(r), t - r);
  }
  int a0 = out[0][2], a1 = out[1][1], a2 = out[2][0], a3 = 0;
  int c0 = above[0][2], c1 = above[1][1], c2 = above[2][0], c3 = 0;
  for (std::size_t t = 3; t < n; ++t) {
    int b = above[0][t];
    out[0][t] = static_cast<std::uint8_t>(a0 = PaethPixel(x[0][t], a0, b, c0));
    c0 = b;
    b = above[1][t - 1];
    out[1][t - 1] = static_cast<std::uint8_t>(a1 = PaethPixel(x[1][t - 1], a1, b, c1));
    c1 = b;
    b = above[2][t - 2];
    out[2][t - 2] = static_cast<std::uint8_t>(a2 = PaethPixel(x[2][t - 2], a2, b, c2));
    c2 = b;
    b = above[3][t - 3];
    out[3][t - 3] = static_cast<std::uint8_t>(a3 = PaethPixel(x[3][t - 3], a3, b, c3));
    c3 = b;
  }
  for (std::size_t t = n; t < n + 3; ++t) {  // and out
    for (std::size_t r = t - n + 1; r < 4; ++r) pixel(static_cast<int>(r), t - r);
  }
}

// The direct path; false means "not a file it takes" and sends the file to cv::imread.
bool DecodeGreyPng(Scratch& s, cv::Mat& image) {
  static constexpr std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const Bytes& f = s.file;
  if (f.size() < 8 + 25 || std::memcmp(f.data(), kSignature, 8) != 0) return false;
  std::uint32_t width = 0, height = 0;
  bool seen_header = false, seen_end = false;
  s.idat.clear();
  for (std::size_t at = 8; at + 12 <= f.size();) {
    const std::uint32_t length = BigEndian32(&f[at]);
    if (length > f.size() - at - 12) return false;  // truncated
    const std::uint8_t* type = &f[at + 4];
    const std::uint8_t* data = type + 4;
    // Every chunk's CRC, as libpng checks the critical ones: a damaged file must not decode
    // to other pixels here than through OpenCV.
    if (libdeflate_crc32(0, type, length + 4) != BigEndian32(data + length)) return false;
    if (std::memcmp(type, "IHDR", 4) == 0) {
      // 8-bit greyscale (colour type 0), deflate, adaptive filtering, not interlaced.
      if (seen_header || length != 13 || data[8] != 8 || data[9] != 0 || data[10] != 0 || data[11] != 0 ||
          data[12] != 0) {
        return false;
      }
      width = BigEndian32(data);
      height = BigEndian32(data + 4);
      seen_header = true;
    } else if (!seen_header) {
      return false;  // IHDR must come first
    } else if (std::memcmp(type, "IDAT", 4) == 0) {
      s.idat.insert(s.idat.end(), data, data + length);
    } else if (std::memcmp(type, "IEND", 4) == 0) {
      seen_end = true;
      break;
    } else if ((type[0] & 0x20) == 0 || std::memcmp(type, "tRNS", 4) == 0 || std::memcmp(type, "eXIf", 4) == 0) {
      return false;  // an unknown critical chunk, transparency or an orientation: OpenCV's call
    }
    at += 12 + length;
  }
  constexpr std::uint64_t kMaxBytes = std::uint64_t{1} << 30;
  const std::uint64_t row_bytes = std::uint64_t{width} + 1;  // the filter type byte first
  if (!seen_end || width == 0 || height == 0 || width > kMaxBytes || row_bytes * height > kMaxBytes) return false;
  s.filtered.resize(static_cast<std::size_t>(row_bytes * height));
  // Exactly this many bytes, Adler-32 checked: a short or long stream falls back.
  if (libdeflate_zlib_decompress(s.inflater.get(), s.idat.data(), s.idat.size(), s.filtered.data(), s.filtered.size(),
                                 nullptr) != LIBDEFLATE_SUCCESS) {
    return false;
  }
  const int rows = static_cast<int>(height), cols = static_cast<int>(width);
  const bool reusable = image.rows == rows && image.cols == cols && image.type() == CV_8UC1 && image.isContinuous() &&
                        image.u != nullptr && image.u->refcount == 1;
  if (!reusable) image = cv::Mat(rows, cols, CV_8UC1);
  s.zero_row.assign(width, 0);
  const auto filtered_row = [&](int y) { return s.filtered.data() + static_cast<std::size_t>(y) * row_bytes; };
  const std::uint8_t* up = s.zero_row.data();
  for (int y = 0; y < rows;) {
    if (y + 4 <= rows && width >= 4 && filtered_row(y)[0] == 4 && filtered_row(y + 1)[0] == 4 &&
        filtered_row(y + 2)[0] == 4 && filtered_row(y + 3)[0] == 4) {
      const std::uint8_t* const x[4] = {filtered_row(y) + 1, filtered_row(y + 1) + 1, filtered_row(y + 2) + 1,
                                        filtered_row(y + 3) + 1};
      std::uint8_t* const out[4] = {image.ptr<std::uint8_t>(y), image.ptr<std::uint8_t>(y + 1),
                                    image.ptr<std::uint8_t>(y + 2), image.ptr<std::uint8_t>(y + 3)};
      UnfilterPaeth4(x, up, out, width);
      up = out[3];
      y += 4;
      continue;
    }
    const std::uint8_t* line = filtered_row(y);
    if (line[0] > 4) return false;
    std::uint8_t* out = image.ptr<std::uint8_t>(y);
    Unfilter(line[0], line + 1, up, out, width);
    up = out;
    ++y;
  }
  return true;
}

}  // namespace

bool ReadGreyImage(const std::filesystem::path& path, cv::Mat& image) {
  thread_local Scratch scratch;
  if (!ReadFile(path, scratch.file)) {
    image.release();
    return false;
  }
  if (scratch.inflater && DecodeGreyPng(scratch, image)) return true;
  image = cv::imread(path.string(), cv::IMREAD_GRAYSCALE);
  return !image.empty();
}

}  // namespace pointguard::datasets
