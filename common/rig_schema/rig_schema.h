// Which DDS topics make up one rig, each with the schema a file or a live
// view carries for it: type name "rockex::<Type>", schema encoding "omgidl",
// schema data the text of the idl/*.idl file defining the type, message
// encoding "cdr" (the sample's bytes as DDS carried them). The recorder
// (MCAP) and the Foxglove bridge (WebSocket) both take their channels from
// here, so a recording and the live view describe a topic identically.
#pragma once

#include <string>
#include <vector>

#include "dds/catalog.h"

namespace rockex::rig_schema {

inline constexpr const char* kSchemaEncoding = "omgidl";
inline constexpr const char* kMessageEncoding = "cdr";

// One rig topic and its schema. A channel derived from the rig's topics
// (the scene: json with a jsonschema) sets the two encodings.
struct TopicSpec {
  std::string dds_topic;   // "RockPose"; for a derived channel its name ("scene")
  std::string type_name;   // "rockex::RockPose" (the schema name)
  std::string idl_text;    // schema data (the IDL text, or a derived channel's schema)
  std::string partition;   // "rig/rig1"
  std::string schema_encoding = kSchemaEncoding;
  std::string message_encoding = kMessageEncoding;
};

// Every Catalog() topic of the rig partition (model_partition false),
// including the SimReset rpc pair (rq/rr: the reset request is the
// scenario's provenance: seed, placement), optionally restricted to
// `only` (dds topic names; empty: all). Throws std::invalid_argument for a
// name in `only` that is not a rig topic.
std::vector<const dds::TopicEntry*> RigTopicEntries(const std::vector<std::string>& only = {});

// TopicSpecs (IDL text from idl/idl_text.h) for `entries` on rig `rig`.
std::vector<TopicSpec> ToTopicSpecs(const std::vector<const dds::TopicEntry*>& entries, const std::string& rig);

// The channel topic of a rig topic, in files and live: "/<rig>/<dds topic>".
std::string ChannelTopic(const std::string& rig, const std::string& dds_topic);

}  // namespace rockex::rig_schema
