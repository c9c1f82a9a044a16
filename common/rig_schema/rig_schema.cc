#include "rig_schema/rig_schema.h"

#include <algorithm>
#include <stdexcept>

#include "dds/types.h"
#include "idl/idl_text.h"

namespace rockex::rig_schema {

std::vector<const dds::TopicEntry*> RigTopicEntries(const std::vector<std::string>& only) {
  std::vector<const dds::TopicEntry*> out;
  for (const auto& e : dds::Catalog()) {
    if (e.model_partition) continue;
    if (!only.empty() && std::find(only.begin(), only.end(), e.topic) == only.end()) continue;
    out.push_back(&e);
  }
  for (const auto& name : only) {
    const dds::TopicEntry* e = dds::FindTopic(name);
    if (e == nullptr || e->model_partition) throw std::invalid_argument("'" + name + "' is not a rig topic");
  }
  return out;
}

std::vector<TopicSpec> ToTopicSpecs(const std::vector<const dds::TopicEntry*>& entries, const std::string& rig) {
  std::vector<TopicSpec> out;
  for (const auto* e : entries) {
    out.push_back(TopicSpec{e->topic, e->type_name, std::string(idl::IdlFileText(e->idl_file)), dds::RigPartition(rig)});
  }
  return out;
}

std::string ChannelTopic(const std::string& rig, const std::string& dds_topic) { return "/" + rig + "/" + dds_topic; }

}  // namespace rockex::rig_schema
