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
  dds_entity_t reader() const override { return reader_.get(); }

 private:
  Reader<T> reader_;
};

template <class T>
TopicEntry Entry(bool model, const char* idl_file, WriterProfile profile) {
  return TopicEntry{TopicTraits<T>::kTopic, TopicTraits<T>::kTypeName, model, TopicTraits<T>::Descriptor(), idl_file,
                    profile, [](const Participant& p, const std::string& partition, const Qos& qos) {
                      return std::unique_ptr<JsonReader>(new TypedJsonReader<T>(p, partition, qos));
                    }};
}
}  // namespace

const std::vector<TopicEntry>& Catalog() {
  using P = WriterProfile;
  static const std::vector<TopicEntry> entries = {
      Entry<rockex_RockPose>(false, "rig", P::kSensor),
      Entry<rockex_BucketState>(false, "rig", P::kSensor),
      Entry<rockex_BucketCommand>(false, "rig", P::kCommand),
      Entry<rockex_ArmSetpoint>(false, "rig", P::kCommand),
      Entry<rockex_ArmFeedback>(false, "rig", P::kSensor),
      Entry<rockex_GroundTruth>(false, "rig", P::kSensor),
      Entry<rockex_SoilProfile>(false, "rig", P::kStatus),
      Entry<rockex_EpisodeEvent>(false, "rig", P::kStatus),
      Entry<rockex_RockEstimate>(false, "estimation", P::kStatus),
      Entry<rockex_ControllerState>(false, "estimation", P::kStatus),
      Entry<rockex_SimResetRequest>(false, "rig", P::kRpcRequest),
      Entry<rockex_SimResetReply>(false, "rig", P::kRpcReply),
      Entry<rockex_ModelStatus>(true, "model", P::kStatus),
      Entry<rockex_PredictRequest>(true, "model", P::kRpcRequest),
      Entry<rockex_PredictReply>(true, "model", P::kRpcReply),
      Entry<rockex_ModelReloadRequest>(true, "model", P::kRpcRequest),
      Entry<rockex_ModelReloadReply>(true, "model", P::kRpcReply),
  };
  return entries;
}

const TopicEntry* FindTopic(const std::string& topic) {
  for (const auto& e : Catalog()) {
    if (e.topic == topic) return &e;
  }
  return nullptr;
}

Qos ReaderQos(const TopicEntry& entry, int32_t depth, bool history) {
  Qos q;
  q.Reliable().KeepLast(depth);
  if (history && entry.writer_profile == WriterProfile::kStatus) {
    q.TransientLocal(depth);
  } else {
    q.Volatile();
  }
  return q;
}

}  // namespace rockex::dds
