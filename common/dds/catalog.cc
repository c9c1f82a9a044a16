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
TopicEntry Entry(bool model, const char* idl_file) {
  return TopicEntry{TopicTraits<T>::kTopic, TopicTraits<T>::kTypeName, model, TopicTraits<T>::Descriptor(), idl_file,
                    [](const Participant& p, const std::string& partition, const Qos& qos) {
                      return std::unique_ptr<JsonReader>(new TypedJsonReader<T>(p, partition, qos));
                    }};
}
}  // namespace

const std::vector<TopicEntry>& Catalog() {
  static const std::vector<TopicEntry> entries = {
      Entry<rockex_RockPose>(false, "rig"),        Entry<rockex_BucketState>(false, "rig"),
      Entry<rockex_BucketCommand>(false, "rig"),   Entry<rockex_ArmSetpoint>(false, "rig"),
      Entry<rockex_ArmFeedback>(false, "rig"),     Entry<rockex_GroundTruth>(false, "rig"),
      Entry<rockex_EpisodeEvent>(false, "rig"),    Entry<rockex_RockEstimate>(false, "estimation"),
      Entry<rockex_ControllerState>(false, "estimation"), Entry<rockex_SimResetRequest>(false, "rig"),
      Entry<rockex_SimResetReply>(false, "rig"),   Entry<rockex_ModelStatus>(true, "model"),
      Entry<rockex_PredictRequest>(true, "model"),   Entry<rockex_PredictReply>(true, "model"),
      Entry<rockex_ModelReloadRequest>(true, "model"), Entry<rockex_ModelReloadReply>(true, "model"),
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
