// The test-only Echo request/reply (idl/rpc_test.idl, idlc target
// rockex_idl_test; library rockex_dds_echo) as rockex topics: the rpc tests
// and `rockex bench-rpc` use them, no service links them.
#pragma once

#include <nlohmann/json.hpp>

#include "dds/topic_traits.h"
#include "rpc_test.h"

namespace rockex::dds {

template <>
struct TopicTraits<rockex_EchoRequest> {
  static const dds_topic_descriptor_t* Descriptor() { return &rockex_EchoRequest_desc; }
  static constexpr const char* kTopic = "rq/Echo";
  static constexpr const char* kTypeName = "rockex::EchoRequest";
};

template <>
struct TopicTraits<rockex_EchoReply> {
  static const dds_topic_descriptor_t* Descriptor() { return &rockex_EchoReply_desc; }
  static constexpr const char* kTopic = "rr/Echo";
  static constexpr const char* kTypeName = "rockex::EchoReply";
};

// Every field, as dds/json.h does for the rig and model types.
nlohmann::json ToJson(const rockex_EchoRequest& s);
nlohmann::json ToJson(const rockex_EchoReply& s);

}  // namespace rockex::dds
