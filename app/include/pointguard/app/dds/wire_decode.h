#pragma once
// The reader's decoding step on its own: from a message as Cyclone hands it over (the
// generated C struct, after Cyclone has checked and deserialised the CDR) to a Sample. The
// fuzz targets feed it what a hostile participant could send; Reader<Sample>::Take runs
// the same code.
#include <string>
#include <vector>

#include <dds/dds.h>

#include "pointguard/app/dds/samples.h"

namespace pointguard::app::dds {

// The IDL type's descriptor (its size and CDR program) for Sample's topic.
template <typename Sample>
const dds_topic_descriptor_t* TopicDescriptor();

// Decodes `message` (a pointer to Sample's generated message struct); false for a message
// that breaks its own consistency (array lengths, bounds), as Take counts as malformed.
template <typename Sample>
bool DecodeMessage(const void* message, Sample* sample, std::vector<std::string>* names);

}  // namespace pointguard::app::dds
