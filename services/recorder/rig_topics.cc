#include "services/recorder/rig_topics.h"

#include <algorithm>
#include <stdexcept>

#include "dds/raw.h"
#include "dds/sample.h"
#include "dds/types.h"
#include "idl/idl_text.h"

namespace rockex::recorder {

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

std::optional<EpisodeMark> ParseEpisodeMark(std::span<const uint8_t> cdr) {
  dds::Owned<rockex_EpisodeEvent> ev;
  std::string why;
  if (!dds::DecodeCdr(cdr, ev, &why)) return std::nullopt;
  EpisodeMark m;
  m.episode = ev->episode;
  if (ev->kind == rockex_EPISODE_BEGIN) {
    m.kind = EpisodeMark::Kind::kBegin;
  } else if (ev->kind == rockex_EPISODE_END) {
    m.kind = EpisodeMark::Kind::kEnd;
  } else {
    return std::nullopt;
  }
  return m;
}

}  // namespace rockex::recorder
