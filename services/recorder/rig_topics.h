// Which DDS topics the recorder records for one rig, and how it recognises
// episode boundaries in the recorded bytes.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "dds/catalog.h"
#include "services/recorder/recorder_core.h"

namespace rockex::recorder {

// Every Catalog() topic of the rig partition (model_partition false),
// including the SimReset rpc pair (rq/rr: the reset request is the
// scenario's provenance: seed, placement), optionally restricted to
// `only` (dds topic names; empty: all). Throws std::invalid_argument for a
// name in `only` that is not a rig topic.
std::vector<const dds::TopicEntry*> RigTopicEntries(const std::vector<std::string>& only = {});

// TopicSpecs (IDL text from idl/idl_text.h) for `entries` on rig `rig`.
std::vector<TopicSpec> ToTopicSpecs(const std::vector<const dds::TopicEntry*>& entries, const std::string& rig);

// The episode mark of EpisodeEvent CDR bytes; nullopt when they do not
// decode (the sample is still recorded, it just does not rotate).
std::optional<EpisodeMark> ParseEpisodeMark(std::span<const uint8_t> cdr);

}  // namespace rockex::recorder
