#include "dds/qos.h"

namespace rockex::dds {

Qos& Qos::Reliable(int64_t max_blocking_ns) {
  dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, max_blocking_ns);
  return *this;
}
Qos& Qos::BestEffort() {
  dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
  return *this;
}
Qos& Qos::KeepLast(int32_t depth) {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, depth);
  return *this;
}
Qos& Qos::KeepAll() {
  dds_qset_history(qos_, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::Volatile() {
  dds_qset_durability(qos_, DDS_DURABILITY_VOLATILE);
  return *this;
}
Qos& Qos::TransientLocal(int32_t depth) {
  dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
  // Retention for late joiners follows durability_service.history (DDS_NOTES.md).
  dds_qset_durability_service(qos_, 0, DDS_HISTORY_KEEP_LAST, depth, DDS_LENGTH_UNLIMITED,
                              DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  return *this;
}
Qos& Qos::Deadline(int64_t period_ns) {
  dds_qset_deadline(qos_, period_ns);
  return *this;
}
Qos& Qos::Liveliness(dds_liveliness_kind_t kind, int64_t lease_ns) {
  dds_qset_liveliness(qos_, kind, lease_ns);
  return *this;
}
Qos& Qos::UserData(const std::string& data) {
  dds_qset_userdata(qos_, data.data(), data.size());
  return *this;
}
Qos& Qos::ResourceLimits(int32_t max_samples, int32_t max_instances, int32_t max_samples_per_instance) {
  dds_qset_resource_limits(qos_, max_samples, max_instances, max_samples_per_instance);
  return *this;
}

std::string QosPolicyName(dds_qos_policy_id_t id) {
  switch (id) {
    case DDS_USERDATA_QOS_POLICY_ID: return "USER_DATA";
    case DDS_DURABILITY_QOS_POLICY_ID: return "DURABILITY";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "PRESENTATION";
    case DDS_DEADLINE_QOS_POLICY_ID: return "DEADLINE";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "LATENCY_BUDGET";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "OWNERSHIP";
    case DDS_OWNERSHIPSTRENGTH_QOS_POLICY_ID: return "OWNERSHIP_STRENGTH";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "LIVELINESS";
    case DDS_TIMEBASEDFILTER_QOS_POLICY_ID: return "TIME_BASED_FILTER";
    case DDS_PARTITION_QOS_POLICY_ID: return "PARTITION";
    case DDS_RELIABILITY_QOS_POLICY_ID: return "RELIABILITY";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "DESTINATION_ORDER";
    case DDS_HISTORY_QOS_POLICY_ID: return "HISTORY";
    case DDS_RESOURCELIMITS_QOS_POLICY_ID: return "RESOURCE_LIMITS";
    case DDS_ENTITYFACTORY_QOS_POLICY_ID: return "ENTITY_FACTORY";
    case DDS_WRITERDATALIFECYCLE_QOS_POLICY_ID: return "WRITER_DATA_LIFECYCLE";
    case DDS_READERDATALIFECYCLE_QOS_POLICY_ID: return "READER_DATA_LIFECYCLE";
    case DDS_TOPICDATA_QOS_POLICY_ID: return "TOPIC_DATA";
    case DDS_GROUPDATA_QOS_POLICY_ID: return "GROUP_DATA";
    case DDS_TRANSPORTPRIORITY_QOS_POLICY_ID: return "TRANSPORT_PRIORITY";
    case DDS_LIFESPAN_QOS_POLICY_ID: return "LIFESPAN";
    case DDS_DURABILITYSERVICE_QOS_POLICY_ID: return "DURABILITY_SERVICE";
    case DDS_PROPERTY_QOS_POLICY_ID: return "PROPERTY";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID: return "TYPE_CONSISTENCY_ENFORCEMENT";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "DATA_REPRESENTATION";
    default: return "policy " + std::to_string(static_cast<int>(id));
  }
}

std::optional<IncompatibleQos> NewRequestedIncompatibleQos(dds_entity_t reader) {
  dds_requested_incompatible_qos_status_t st{};
  if (dds_get_requested_incompatible_qos_status(reader, &st) != DDS_RETCODE_OK || st.total_count_change == 0) {
    return std::nullopt;
  }
  return IncompatibleQos{st.total_count, QosPolicyName(static_cast<dds_qos_policy_id_t>(st.last_policy_id))};
}

namespace profile {
Qos Sensor(int32_t depth) {
  Qos q;
  q.Reliable().KeepLast(depth).Volatile();
  return q;
}
Qos Command() {
  Qos q;
  q.Reliable(DDS_MSECS(200)).KeepLast(16).Volatile();
  return q;
}
Qos Status(int32_t depth) {
  Qos q;
  q.Reliable().KeepLast(depth).TransientLocal(depth);
  return q;
}
Qos RpcRequest(int32_t depth) {
  Qos q;
  q.Reliable(DDS_MSECS(500)).KeepLast(depth).Volatile();
  return q;
}
Qos RpcReply(int32_t depth) {
  Qos q;
  q.Reliable(DDS_MSECS(500)).KeepLast(depth).Volatile();
  return q;
}
Qos Recorder(int32_t depth) {
  Qos q;
  q.Reliable().KeepLast(depth).Volatile();
  return q;
}
}  // namespace profile

}  // namespace rockex::dds
