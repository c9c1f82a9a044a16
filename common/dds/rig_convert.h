// The rig's DDS samples (idl/rig.idl, idl/estimation.idl) <-> their plain
// types (common/rig/messages.h): one ToDds and one FromDds per type, used by
// every service and offline tool. ToDds fills every field of `out` (bounded
// strings truncated to their bound, always terminated); FromDds copies every
// field. Enums map by value (the IDL's order); an out-of-range EstimateNote
// from the wire reads as kUpdated.
#pragma once

#include "dds/types.h"
#include "rig/messages.h"

namespace rockex::dds {

void ToDds(const rig::RockPose& in, rockex_RockPose& out);
rig::RockPose FromDds(const rockex_RockPose& in);

void ToDds(const rig::BucketState& in, rockex_BucketState& out);
rig::BucketState FromDds(const rockex_BucketState& in);

void ToDds(const rig::BucketCommand& in, rockex_BucketCommand& out);
rig::BucketCommand FromDds(const rockex_BucketCommand& in);

void ToDds(const rig::EpisodeEvent& in, rockex_EpisodeEvent& out);
rig::EpisodeEvent FromDds(const rockex_EpisodeEvent& in);

// RockEstimate.episode is not on the wire: FromDds leaves it 0.
void ToDds(const rig::RockEstimate& in, rockex_RockEstimate& out);
rig::RockEstimate FromDds(const rockex_RockEstimate& in);

rockex_BucketMode ToDds(rig::BucketMode v);
rockex_CommandKind ToDds(rig::CommandKind v);

}  // namespace rockex::dds
