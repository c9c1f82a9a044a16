#include "dds/catalog.h"

#include "dds/endpoint.h"
#include "dds/json.h"

namespace rockex::dds {
namespace {
template <class T>
class TypedJsonReader final : public JsonReader {
 public:
  TypedJsonReader(const Participant& p, const std::string& partition, const Qos& qos) : reader_(p, partition, qos) {}
  std::vector<nlohmann::json> Take() override {
    std::vector<nlohmann::json> out;
    for (auto& s : reader_.TakeValid()) out.push_back(ToJson(*s));
    return out;
  }
  dds_entity_t condition() const override { return reader_.condition(); }

 private:
  Reader<T> reader_;
};

template <class T>
TopicEntry Entry(bool model) {
  return TopicEntry{TopicTraits<T>::kTopic, TopicTraits<T>::kTypeName, model,
                    [](const Participant& p, const std::string& partition, const Qos& qos) {
                      return std::unique_ptr<JsonReader>(new TypedJsonReader<T>(p, partition, qos));
                    }};
}
}  // namespace

const std::vector<TopicEntry>& Catalog() {
  static const std::vector<TopicEntry> entries = {
      Entry<rockex_RockPose>(false),        Entry<rockex_BucketState>(false),
      Entry<rockex_BucketCommand>(false),   Entry<rockex_ArmSetpoint>(false),
      Entry<rockex_ArmFeedback>(false),     Entry<rockex_GroundTruth>(false),
      Entry<rockex_EpisodeEvent>(false),    Entry<rockex_RockEstimate>(false),
      Entry<rockex_ControllerState>(false), Entry<rockex_SimResetRequest>(false),
      Entry<rockex_SimResetReply>(false),   Entry<rockex_ModelStatus>(true),
      Entry<rockex_PredictRequest>(true),   Entry<rockex_PredictReply>(true),
      Entry<rockex_ModelReloadRequest>(true), Entry<rockex_ModelReloadReply>(true),
  };
  return entries;
}

const TopicEntry* FindTopic(const std::string& topic) {
  for (const auto& e : Catalog()) {
    if (e.topic == topic) return &e;
  }
  return nullptr;
}

}  // namespace rockex::dds
