#pragma once
// A DDS sample as a node receives it from any participant on the domain: CDR bytes (the
// 4-byte encapsulation header, then the payload) checked and byte-swapped by Cyclone's own
// normaliser, deserialised by Cyclone into the generated C struct (what a reader's loan
// holds), decoded by the reader's code (wire_decode.h) and passed through the input gate.
// That is Cyclone's receive path without the network (ddsi serdata_default: from_ser
// normalises, to_sample reads).
#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "pointguard/app/dds/target_gate.h"
#include "pointguard/app/dds/wire_decode.h"

namespace pointguard::fuzz {

// kCanary bytes of a known value beside a buffer, to catch writes outside it.
constexpr std::size_t kCanary = 64;
inline void FillCanary(unsigned char* canary) { std::memset(canary, 0xa5, kCanary); }
inline void CheckCanary(const unsigned char* canary, const char* what) {
  for (std::size_t i = 0; i < kCanary; ++i) {
    if (canary[i] != 0xa5) {
      std::fprintf(stderr, "%s\n", what);
      std::abort();
    }
  }
}

// `size` bytes that end at an inaccessible page, after a canary.
class GuardedBytes {
 public:
  explicit GuardedBytes(std::size_t size) {
    const std::size_t page = static_cast<std::size_t>(::sysconf(_SC_PAGESIZE));
    pages_ = (size + kCanary + page - 1) / page * page;
    base_ = static_cast<unsigned char*>(::mmap(nullptr, pages_ + page, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0));
    if (base_ == MAP_FAILED || ::mprotect(base_ + pages_, page, PROT_NONE) != 0) std::abort();
    data_ = base_ + pages_ - size;
    FillCanary(data_ - kCanary);
  }
  ~GuardedBytes() { ::munmap(base_, pages_ + static_cast<std::size_t>(::sysconf(_SC_PAGESIZE))); }
  GuardedBytes(const GuardedBytes&) = delete;
  GuardedBytes& operator=(const GuardedBytes&) = delete;
  char* data() { return reinterpret_cast<char*>(data_); }
  void CheckCanary(const char* what) const { fuzz::CheckCanary(data_ - kCanary, what); }

 private:
  std::size_t pages_ = 0;
  unsigned char* base_ = nullptr;
  unsigned char* data_ = nullptr;
};

// Runs `use(sample)` on a sample that made it through decoding.
template <typename Sample, typename Use>
void ReceiveCdr(const std::uint8_t* data, std::size_t size, std::vector<std::string>* names, Use use) {
  if (size < 4 || size > (1u << 20)) return;
  // Encapsulation identifier (big-endian): CDR_BE 0, CDR_LE 1, CDR2_BE 6, CDR2_LE 7; final
  // types take no others.
  if (data[0] != 0) return;
  const std::uint8_t id = data[1];
  if (id != 0 && id != 1 && id != 6 && id != 7) return;
  const bool little_endian = (id & 1) != 0;
  const bool bswap = little_endian != (__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__);
  const std::uint32_t xcdr = id >= 6 ? 2u : 1u;  // XCDR version (q_protocol.h CDR_ENC_VERSION_*)
  const dds_topic_descriptor_t* descriptor = app::dds::TopicDescriptor<Sample>();
  // Cyclone (libddsc) is not instrumented, so ASan sees none of its reads and writes. The
  // payload ends where an inaccessible page begins, so reading or writing past its end faults,
  // and a canary before it and after the message struct catch writes outside them. As on the
  // wire, the payload fills whole 4-byte units and the options' low two bits count the padding
  // at its end, which the normaliser is not given (serdata_default's from_ser): Cyclone's
  // reader may read into that padding, which is inside the buffer it received.
  //
  // Finding (Cyclone 0.10.2, Debian's): on XCDR2 samples the normaliser accepts, dds_stream_read
  // can read up to 4 bytes past the normalised size (regressions/dds_command/
  // cyclone-xcdr2-overread-*). It cannot be fixed here; the guard page sits 4 bytes further for
  // XCDR2 so that the campaign goes on looking for anything worse.
  constexpr std::uint32_t kKnownXcdr2Overread = 4;
  const std::uint32_t received = static_cast<std::uint32_t>(size - 4);
  const std::uint32_t pad = data[3] & 3u;
  if (pad > received) return;
  const std::uint32_t payload = received - pad;
  GuardedBytes buffer(((received + 3u) & ~3u) + (xcdr == 2 ? kKnownXcdr2Overread : 0u));
  std::memcpy(buffer.data(), data + 4, received);
  std::uint32_t offset = 0;
  const bool normalised = dds_stream_normalize_data(buffer.data(), &offset, payload, bswap, xcdr, descriptor->m_ops) != nullptr;
  buffer.CheckCanary("dds_stream_normalize_data wrote before the payload");
  if (!normalised) return;
  auto* message = static_cast<unsigned char*>(std::calloc(1, descriptor->m_size + kCanary));
  FillCanary(message + descriptor->m_size);
  dds_istream_t is{reinterpret_cast<const unsigned char*>(buffer.data()), payload, 0, xcdr};
  dds_stream_read(&is, reinterpret_cast<char*>(message), descriptor->m_ops);
  buffer.CheckCanary("dds_stream_read wrote before the payload");
  CheckCanary(message + descriptor->m_size, "dds_stream_read wrote past the sample");
  Sample sample{};
  if (app::dds::DecodeMessage<Sample>(message, &sample, names)) use(sample);
  dds_stream_free_sample(message, descriptor->m_ops);
  std::free(message);
}

}  // namespace pointguard::fuzz
