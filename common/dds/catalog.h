// The rockex topic catalogue at run time: for tools that handle topics by
// name (`rockex echo`, `rockex topics`, the recorder): name, type, partition
// kind, and a reader that yields samples as JSON.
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
};

struct TopicEntry {
  std::string topic;       // "RockPose", "rq/Predict", ...
  std::string type_name;   // "rockex::RockPose"
  bool model_partition;    // true: partition "model"; false: "rig/<id>"
  const dds_topic_descriptor_t* descriptor;  // for raw (CDR) readers and writers
  std::string idl_file;    // base name of the idl/*.idl file defining the type ("rig", ...)
  std::function<std::unique_ptr<JsonReader>(const Participant&, const std::string& partition, const Qos&)> make_reader;
};

const std::vector<TopicEntry>& Catalog();
// nullptr when unknown.
const TopicEntry* FindTopic(const std::string& topic);

}  // namespace rockex::dds
