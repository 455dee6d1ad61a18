#pragma once
// A DDS sample as a node receives it from any participant on the domain: CDR bytes (the
// 4-byte encapsulation header, then the payload) checked and byte-swapped by Cyclone's own
// normaliser, deserialised by Cyclone into the generated C struct (what a reader's loan
// holds), decoded by the reader's code (wire_decode.h) and passed through the input gate.
// That is Cyclone's receive path without the network (ddsi serdata_default: from_ser
// normalises, to_sample reads).
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include "pointguard/app/dds/target_gate.h"
#include "pointguard/app/dds/wire_decode.h"

namespace pointguard::fuzz {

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
  // The payload in its own allocation, so that ASan sees any read past its end.
  const std::uint32_t payload = static_cast<std::uint32_t>(size - 4);
  std::vector<char> buffer(data + 4, data + size);
  std::uint32_t offset = 0;
  if (dds_stream_normalize_data(buffer.data(), &offset, payload, bswap, xcdr, descriptor->m_ops) == nullptr) return;
  void* message = std::calloc(1, descriptor->m_size);
  dds_istream_t is{reinterpret_cast<const unsigned char*>(buffer.data()), payload, 0, xcdr};
  dds_stream_read(&is, static_cast<char*>(message), descriptor->m_ops);
  Sample sample{};
  if (app::dds::DecodeMessage<Sample>(message, &sample, names)) use(sample);
  dds_stream_free_sample(message, descriptor->m_ops);
  std::free(message);
}

}  // namespace pointguard::fuzz
