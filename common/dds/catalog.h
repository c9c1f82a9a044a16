// The rockex topic catalogue at run time: for tools that handle topics by
// name (`rockex echo`, `rockex topics`, the recorder): name, type, partition
// kind, the QoS profile its writers use (idl/README.md's table), and a reader
// that yields samples as JSON.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dds/participant.h"
#include "dds/qos.h"

namespace rockex::dds {

class JsonReader {
 public:
  virtual ~JsonReader() = default;
  virtual std::vector<nlohmann::json> Take() = 0;
  virtual dds_entity_t condition() const = 0;
  // The DDS reader itself (for its status: matches, incompatible QoS).
  virtual dds_entity_t reader() const = 0;
};

// The QoS profile (dds/qos.h) that every rockex writer of a topic uses.
enum class WriterProfile {
  kSensor,      // reliable, volatile (RockPose, BucketState, ArmFeedback, GroundTruth)
  kCommand,     // reliable, volatile (BucketCommand, ArmSetpoint)
  kStatus,      // reliable, transient-local (EpisodeEvent, SoilProfile, RockEstimate, ControllerState, ModelStatus)
  kRpcRequest,  // reliable, volatile (rq/...)
  kRpcReply,    // reliable, volatile (rr/...)
};

struct TopicEntry {
  std::string topic;       // "RockPose", "rq/Predict", ...
  std::string type_name;   // "rockex::RockPose"
  bool model_partition;    // true: partition "model"; false: "rig/<id>"
  const dds_topic_descriptor_t* descriptor;  // for raw (CDR) readers and writers
  std::string idl_file;    // base name of the idl/*.idl file defining the type ("rig", ...)
  WriterProfile writer_profile;
  std::function<std::unique_ptr<JsonReader>(const Participant&, const std::string& partition, const Qos&)> make_reader;
};

const std::vector<TopicEntry>& Catalog();
// nullptr when unknown.
const TopicEntry* FindTopic(const std::string& topic);

// A reader QoS that matches every rockex writer of `entry` (a reader may not
// ask for more durability or reliability than a writer offers, or the two
// never match): reliable, keep-last `depth`, and transient-local for status
// topics so a late joiner gets the writers' history, volatile for the rest.
// `history` false: volatile on every topic (no history; matches any writer).
Qos ReaderQos(const TopicEntry& entry, int32_t depth, bool history = true);

}  // namespace rockex::dds
