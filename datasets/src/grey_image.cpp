#include "pointguard/datasets/grey_image.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <span>
#include <vector>

#include <libdeflate.h>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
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
  Bytes idat, filtered, zero_row;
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

#if defined(__SSE2__)
// Eight consecutive Paeth rows as a wavefront in the eight 16-bit lanes of one SSE2 register:
// at step t, lane r reconstructs row r's pixel t - r. Its left neighbour a is the lane's own
// previous result, the pixel above b is lane r - 1's previous result (for lane 0, the row
// above the block) and c is the previous step's b, so one step is one vector Paeth with no
// memory traffic; 8x8 transposes turn rows into steps and back. About 3x faster than four
// interleaved scalar rows. x[r], out[r]: row r's filtered bytes and output; up: the row above.
inline __m128i Abs16(__m128i v) { return _mm_max_epi16(v, _mm_sub_epi16(_mm_setzero_si128(), v)); }

inline __m128i Select16(__m128i mask, __m128i yes, __m128i no) {
  return _mm_or_si128(_mm_and_si128(mask, yes), _mm_andnot_si128(mask, no));
}

// PaethPixel on eight lanes.
inline __m128i PaethLanes(__m128i filtered, __m128i a, __m128i b, __m128i c) {
  const __m128i pa = Abs16(_mm_sub_epi16(b, c)), pb = Abs16(_mm_sub_epi16(a, c));
  const __m128i pc = Abs16(_mm_sub_epi16(_mm_add_epi16(a, b), _mm_add_epi16(c, c)));
  const __m128i predictor = Select16(_mm_cmplt_epi16(pb, pa), b, a);
  const __m128i nearest = _mm_min_epi16(pa, pb);
  return _mm_and_si128(_mm_add_epi16(filtered, Select16(_mm_cmplt_epi16(pc, nearest), c, predictor)),
                       _mm_set1_epi16(0xff));
}

// v[j] lane r becomes v[r] lane j.
inline void Transpose8x8(__m128i v[8]) {
  __m128i t[8], u[8];
  for (int i = 0; i < 4; ++i) {
    t[2 * i] = _mm_unpacklo_epi16(v[2 * i], v[2 * i + 1]);
    t[2 * i + 1] = _mm_unpackhi_epi16(v[2 * i], v[2 * i + 1]);
  }
  for (int i = 0; i < 2; ++i) {
    u[4 * i] = _mm_unpacklo_epi32(t[4 * i], t[4 * i + 2]);
    u[4 * i + 1] = _mm_unpackhi_epi32(t[4 * i], t[4 * i + 2]);
    u[4 * i + 2] = _mm_unpacklo_epi32(t[4 * i + 1], t[4 * i + 3]);
    u[4 * i + 3] = _mm_unpackhi_epi32(t[4 * i + 1], t[4 * i + 3]);
  }
  for (int i = 0; i < 4; ++i) {
    v[2 * i] = _mm_unpacklo_epi64(u[i], u[i + 4]);
    v[2 * i + 1] = _mm_unpackhi_epi64(u[i], u[i + 4]);
  }
}

// Lane 0 of `up` shifted down by J lanes (J is an immediate for SSE2).
template <int J>
inline __m128i UpLane(__m128i up) {
  return _mm_and_si128(_mm_srli_si128(up, 2 * J), _mm_cvtsi32_si128(0xffff));
}

template <int J>
inline void WavefrontStep(const __m128i steps[8], __m128i up, __m128i& a, __m128i& c, __m128i result[8]) {
  const __m128i b = _mm_or_si128(_mm_slli_si128(a, 2), UpLane<J>(up));
  a = result[J] = PaethLanes(steps[J], a, b, c);
  c = b;
}

void UnfilterPaeth8(const std::uint8_t* const x[8], const std::uint8_t* up, std::uint8_t* const out[8], std::size_t n) {
  const std::uint8_t* const above[8] = {up, out[0], out[1], out[2], out[3], out[4], out[5], out[6]};
  const auto pixel = [&](std::size_t r, std::size_t i) {
    const int a = i > 0 ? out[r][i - 1] : 0, c = i > 0 ? above[r][i - 1] : 0;
    out[r][i] = static_cast<std::uint8_t>(PaethPixel(x[r][i], a, above[r][i], c));
  };
  // Step t holds the pixels (r, t - r) inside the row; the vector loop takes the steps where
  // all eight are, eight steps at a time, and the scalar loops the staircases either side.
  const auto scalar_step = [&](std::size_t t) {
    for (std::size_t r = 0; r < 8; ++r) {
      if (t >= r && t - r < n) pixel(r, t - r);
    }
  };
  std::size_t t = 0;
  for (; t < 7; ++t) scalar_step(t);
  if (t + 8 <= n) {
    // Lane r's left neighbour and up-left pixel before step 7: (r, 6 - r), above it; none in lane 7.
    alignas(16) std::int16_t a0[8] = {}, c0[8] = {};
    for (std::size_t r = 0; r < 7; ++r) {
      a0[r] = out[r][6 - r];
      c0[r] = above[r][6 - r];
    }
    __m128i a = _mm_load_si128(reinterpret_cast<const __m128i*>(a0));
    __m128i c = _mm_load_si128(reinterpret_cast<const __m128i*>(c0));
    const __m128i zero = _mm_setzero_si128();
    for (; t + 8 <= n; t += 8) {
      __m128i steps[8], result[8];
      for (std::size_t r = 0; r < 8; ++r) {
        steps[r] = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(x[r] + t - r)), zero);
      }
      Transpose8x8(steps);
      const __m128i up8 = _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(up + t)), zero);
      WavefrontStep<0>(steps, up8, a, c, result);
      WavefrontStep<1>(steps, up8, a, c, result);
      WavefrontStep<2>(steps, up8, a, c, result);
      WavefrontStep<3>(steps, up8, a, c, result);
      WavefrontStep<4>(steps, up8, a, c, result);
      WavefrontStep<5>(steps, up8, a, c, result);
      WavefrontStep<6>(steps, up8, a, c, result);
      WavefrontStep<7>(steps, up8, a, c, result);
      Transpose8x8(result);
      for (std::size_t r = 0; r < 8; ++r) {
        _mm_storel_epi64(reinterpret_cast<__m128i*>(out[r] + t - r), _mm_packus_epi16(result[r], result[r]));
      }
    }
  }
  for (; t < n + 7; ++t) scalar_step(t);
}
#endif

constexpr std::uint8_t kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};

// The direct path; false means "not a file it takes" and sends the file to OpenCV.
bool DecodeGreyPng(std::span<const std::uint8_t> f, Scratch& s, cv::Mat& image) {
  if (f.size() < 8 + 25 || std::memcmp(f.data(), kPngSignature, 8) != 0) return false;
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
  // Deflate expands at most 1032:1: a header claiming more pixels than the data can hold is
  // not allocated for (a 2 kB file claiming 30000x30000 asked for 900 MB).
  constexpr std::uint64_t kMaxInflateRatio = 1032;
  const std::uint64_t row_bytes = std::uint64_t{width} + 1;  // the filter type byte first
  if (!seen_end || width == 0 || height == 0 || width > kMaxBytes || row_bytes * height > kMaxBytes ||
      row_bytes * height > kMaxInflateRatio * s.idat.size() + 64) {
    return false;
  }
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
  const auto paeth_rows = [&](int y, int count) {
    if (y + count > rows || width < static_cast<std::uint32_t>(count)) return false;
    for (int r = 0; r < count; ++r) {
      if (filtered_row(y + r)[0] != 4) return false;
    }
    return true;
  };
  for (int y = 0; y < rows;) {
#if defined(__SSE2__)
    if (paeth_rows(y, 8)) {
      const std::uint8_t* x[8];
      std::uint8_t* out[8];
      for (int r = 0; r < 8; ++r) {
        x[r] = filtered_row(y + r) + 1;
        out[r] = image.ptr<std::uint8_t>(y + r);
      }
      UnfilterPaeth8(x, up, out, width);
      up = out[7];
      y += 8;
      continue;
    }
#endif
    if (paeth_rows(y, 4)) {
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

// A PNG chunk, before IEND, whose length runs past the end of the file. libpng allocates and
// zeroes the claimed length before it finds the end: through OpenCV, a 120-byte file with a
// 2 GB tEXt chunk cost 2 GB and 9 s (found by fuzz.png_decode). Such a file is truncated or
// corrupt and OpenCV refuses it in the end too, so it is refused here without that cost.
bool PngClaimsMoreThanItHolds(std::span<const std::uint8_t> f) {
  if (f.size() < 8 || std::memcmp(f.data(), kPngSignature, 8) != 0) return false;
  for (std::size_t at = 8; at + 8 <= f.size();) {
    const std::uint32_t length = BigEndian32(&f[at]);
    if (length > f.size() - at - 8) return true;
    if (std::memcmp(&f[at + 4], "IEND", 4) == 0) return false;
    at += 12 + static_cast<std::size_t>(length);
  }
  return false;
}

bool DecodeGreyImage(std::span<const std::uint8_t> bytes, cv::Mat& image) {
  thread_local Scratch scratch;
  if (scratch.inflater && DecodeGreyPng(bytes, scratch, image)) return true;
  if (PngClaimsMoreThanItHolds(bytes)) {
    image.release();
    return false;
  }
  try {
    // imdecode takes a Mat; this one only views the bytes (OpenCV does not write to it).
    const cv::Mat view(1, static_cast<int>(bytes.size()), CV_8UC1, const_cast<std::uint8_t*>(bytes.data()));
    image = bytes.empty() || bytes.size() > static_cast<std::size_t>(INT32_MAX) ? cv::Mat() : cv::imdecode(view, cv::IMREAD_GRAYSCALE);
  } catch (const cv::Exception&) {
    // OpenCV throws for some headers (a 60000x60000 PNG is over its pixel limit): unreadable, like
    // a truncated file, so a batch goes on.
    image.release();
  }
  return !image.empty();
}

bool ReadGreyImage(const std::filesystem::path& path, cv::Mat& image) {
  thread_local Bytes file;
  if (!ReadFile(path, file)) {
    image.release();
    return false;
  }
  return DecodeGreyImage(file, image);
}

}  // namespace pointguard::datasets
