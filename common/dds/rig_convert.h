// The rig's DDS samples (idl/rig.idl, idl/estimation.idl) <-> their plain
// types (common/rig/messages.h): one ToDds and one FromDds per type, used by
// every service and offline tool. ToDds fills every field of `out` (bounded
// strings truncated to their bound, always terminated); FromDds copies every
// field. Enums map by value (the IDL's order).
//
// An enum field from the wire holding a value the IDL does not name (a peer
// built from another IDL, a corrupt sample) is never passed on as an unnamed
// enumerator: the checked FromDds(in, error) returns nullopt with `error`
// naming the field and the value, for the caller to reject the sample and
// count it (and log it once); the one-argument FromDds throws BadSample.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

#include "dds/types.h"
#include "rig/messages.h"

namespace rockex::dds {

// A sample that names no valid value of one of its enum fields.
class BadSample : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

void ToDds(const rig::RockPose& in, rockex_RockPose& out);
rig::RockPose FromDds(const rockex_RockPose& in);

void ToDds(const rig::BucketState& in, rockex_BucketState& out);
std::optional<rig::BucketState> FromDds(const rockex_BucketState& in, std::string& error);
rig::BucketState FromDds(const rockex_BucketState& in);  // throws BadSample

void ToDds(const rig::BucketCommand& in, rockex_BucketCommand& out);
std::optional<rig::BucketCommand> FromDds(const rockex_BucketCommand& in, std::string& error);
rig::BucketCommand FromDds(const rockex_BucketCommand& in);  // throws BadSample

void ToDds(const rig::EpisodeEvent& in, rockex_EpisodeEvent& out);
std::optional<rig::EpisodeEvent> FromDds(const rockex_EpisodeEvent& in, std::string& error);
rig::EpisodeEvent FromDds(const rockex_EpisodeEvent& in);  // throws BadSample

// RockEstimate.episode is not on the wire: FromDds leaves it 0.
void ToDds(const rig::RockEstimate& in, rockex_RockEstimate& out);
std::optional<rig::RockEstimate> FromDds(const rockex_RockEstimate& in, std::string& error);
rig::RockEstimate FromDds(const rockex_RockEstimate& in);  // throws BadSample

void ToDds(const rig::ControllerState& in, rockex_ControllerState& out);
std::optional<rig::ControllerState> FromDds(const rockex_ControllerState& in, std::string& error);
rig::ControllerState FromDds(const rockex_ControllerState& in);  // throws BadSample

rockex_BucketMode ToDds(rig::BucketMode v);
rockex_CommandKind ToDds(rig::CommandKind v);

}  // namespace rockex::dds
