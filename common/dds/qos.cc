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
