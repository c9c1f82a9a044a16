// Which DDS topics the recorder records for one rig, and how it recognises
// episode boundaries in the recorded bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dds/catalog.h"
#include "rig_schema/rig_schema.h"
#include "services/recorder/recorder_core.h"

namespace rockex::recorder {

// The rig's topics and their schemas (one source for files and live view).
using rig_schema::RigTopicEntries;
using rig_schema::ToTopicSpecs;

// The EpisodeEvent of CDR bytes; nullopt when they do not decode or name no
// kind (the sample is still recorded, it just does not rotate).
std::optional<rig::EpisodeEvent> ParseEpisodeEvent(std::span<const uint8_t> cdr);

}  // namespace rockex::recorder
