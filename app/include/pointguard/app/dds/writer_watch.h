#pragma once
// Who else writes a topic: the writers of one topic name in other participants on the
// domain, from Cyclone's built-in DCPSPublication topic. A second control-node on the same
// domain interleaves two robots on rt/joint_states; the node warns about it with this.
#include <cstddef>
#include <set>
#include <string>

#include <dds/dds.h>

#include "pointguard/app/dds/domain.h"

namespace pointguard::app::dds {

class WriterWatch {
 public:
  // Throws std::runtime_error naming the topic on a DDS error.
  WriterWatch(const Participant& participant, std::string topic);
  WriterWatch(dds_entity_t participant, std::string topic);
  ~WriterWatch();
  WriterWatch(const WriterWatch&) = delete;
  WriterWatch& operator=(const WriterWatch&) = delete;

  // Alive writers of the topic in participants other than this one, as discovered so far.
  // Never blocks; call from one thread.
  std::size_t OtherWriters();
  const std::string& topic() const { return topic_; }

 private:
  std::string topic_;
  dds_guid_t own_participant_{};
  dds_entity_t reader_ = 0;
  std::set<dds_instance_handle_t> others_;  // alive publications of the topic elsewhere
};

}  // namespace pointguard::app::dds
