#include "pointguard/app/dds/writer_watch.h"

#include <array>
#include <cstring>
#include <utility>
#include <stdexcept>

namespace pointguard::app::dds {

WriterWatch::WriterWatch(const Participant& participant, std::string topic)
    : WriterWatch(participant.handle(), std::move(topic)) {}

WriterWatch::WriterWatch(dds_entity_t participant, std::string topic) : topic_(std::move(topic)) {
  if (dds_get_guid(participant, &own_participant_) != DDS_RETCODE_OK) {
    throw std::runtime_error(topic_ + ": cannot get the participant's GUID");
  }
  reader_ = dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  if (reader_ < 0) {
    throw std::runtime_error(topic_ + ": cannot read DCPSPublication: " + dds_strretcode(reader_));
  }
}

WriterWatch::~WriterWatch() {
  if (reader_ > 0) dds_delete(reader_);
}

std::size_t WriterWatch::OtherWriters() {
  constexpr std::size_t kBatch = 64;
  std::array<void*, kBatch> samples{};
  std::array<dds_sample_info_t, kBatch> infos{};
  for (;;) {
    const dds_return_t n = dds_take(reader_, samples.data(), infos.data(), kBatch, kBatch);
    if (n <= 0) break;
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      const dds_sample_info_t& info = infos[i];
      if (info.instance_state != DDS_IST_ALIVE) {
        others_.erase(info.instance_handle);
        continue;
      }
      if (!info.valid_data) continue;
      const auto* endpoint = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      const bool same_topic = endpoint->topic_name != nullptr && topic_ == endpoint->topic_name;
      const bool own = std::memcmp(endpoint->participant_key.v, own_participant_.v, sizeof(own_participant_.v)) == 0;
      if (same_topic && !own) others_.insert(info.instance_handle);
    }
    dds_return_loan(reader_, samples.data(), n);
  }
  return others_.size();
}

}  // namespace pointguard::app::dds
