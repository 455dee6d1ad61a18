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

// PNG filters (ISO/IEC 15948 section 9) for one byte per pixel: x is this row's filtered
// bytes, up the previous reconstructed row (zeros above the first), out this row.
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
    default: {  // 4, Paeth: the neighbour (left a, up b, up-left c) nearest to a + b - c;
                // ties prefer a, then b. Selects instead of branches: noise defeats prediction.
      int a = 0, c = 0;
      for (std::size_t i = 0; i < n; ++i) {
        const int b = up[i];
        const int pa = std::abs(b - c), pb = std::abs(a - c), pc = std::abs(a + b - 2 * c);
        int predictor = pb < pa ? b : a;
        const int nearest = pb < pa ? pb : pa;
        predictor = pc < nearest ? c : predictor;
        a = (x[i] + predictor) & 0xff;
        out[i] = static_cast<std::uint8_t>(a);
        c = b;
      }
      break;
    }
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
  const std::uint8_t* up = s.zero_row.data();
  for (int y = 0; y < rows; ++y) {
    const std::uint8_t* line = s.filtered.data() + static_cast<std::size_t>(y) * row_bytes;
    if (line[0] > 4) return false;
    std::uint8_t* out = image.ptr<std::uint8_t>(y);
    Unfilter(line[0], line + 1, up, out, width);
    up = out;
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
