#include "dds/endpoint.h"

#include "dds/qos.h"

namespace rockex::dds::detail {

dds_entity_t CreateTopic(const Participant& p, const dds_topic_descriptor_t* desc, const std::string& name) {
  return Check(dds_create_topic(p.get(), desc, name.c_str(), nullptr, nullptr), "creating topic " + name);
}

namespace {
Qos PartitionQos(const std::string& partition) {
  Qos q;
  if (!partition.empty()) dds_qset_partition1(q.get(), partition.c_str());
  return q;
}
}  // namespace

dds_entity_t CreatePublisher(const Participant& p, const std::string& partition) {
  return Check(dds_create_publisher(p.get(), PartitionQos(partition).get(), nullptr),
               "creating publisher for partition '" + partition + "'");
}

dds_entity_t CreateSubscriber(const Participant& p, const std::string& partition) {
  return Check(dds_create_subscriber(p.get(), PartitionQos(partition).get(), nullptr),
               "creating subscriber for partition '" + partition + "'");
}

uint32_t CurrentMatches(dds_entity_t entity, bool is_writer) {
  if (is_writer) {
    dds_publication_matched_status_t st{};
    Check(dds_get_publication_matched_status(entity, &st), "publication matched status");
    return st.current_count;
  }
  dds_subscription_matched_status_t st{};
  Check(dds_get_subscription_matched_status(entity, &st), "subscription matched status");
  return st.current_count;
}

bool WaitForMatches(dds_entity_t entity, bool is_writer, uint32_t n, std::chrono::nanoseconds timeout) {
  const dds_entity_t participant = dds_get_participant(entity);
  Entity ws(Check(dds_create_waitset(participant), "waitset"));
  Check(dds_set_status_mask(entity, is_writer ? DDS_PUBLICATION_MATCHED_STATUS : DDS_SUBSCRIPTION_MATCHED_STATUS),
        "status mask");
  Check(dds_waitset_attach(ws.get(), entity, entity), "waitset attach");
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (CurrentMatches(entity, is_writer) < n) {
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    Check(dds_waitset_wait(ws.get(), nullptr, 0, ToDdsDuration(left)), "waitset wait");
  }
  dds_waitset_detach(ws.get(), entity);
  return true;
}

bool WaitOnCondition(dds_entity_t reader, dds_entity_t condition, std::chrono::nanoseconds timeout) {
  Entity ws(Check(dds_create_waitset(dds_get_participant(reader)), "waitset"));
  Check(dds_waitset_attach(ws.get(), condition, condition), "waitset attach");
  const dds_return_t n = Check(dds_waitset_wait(ws.get(), nullptr, 0, ToDdsDuration(timeout)), "waitset wait");
  dds_waitset_detach(ws.get(), condition);
  return n > 0;
}

}  // namespace rockex::dds::detail
