// The named QoS profiles of rockex, defined once and reused by every service
// (see idl/README.md for which topic uses which).
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <optional>
#include <string>

namespace rockex::dds {

// Owning wrapper of dds_qos_t.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos& other) : qos_(dds_create_qos()) { dds_copy_qos(qos_, other.qos_); }
  Qos& operator=(const Qos& other) {
    if (this != &other) dds_copy_qos(qos_, other.qos_);
    return *this;
  }
  dds_qos_t* get() const { return qos_; }

  Qos& Reliable(int64_t max_blocking_ns = DDS_MSECS(100));
  Qos& BestEffort();
  Qos& KeepLast(int32_t depth);
  Qos& KeepAll();
  Qos& Volatile();
  // Late joiners get the last `depth` samples per instance.
  Qos& TransientLocal(int32_t depth);
  Qos& Deadline(int64_t period_ns);
  Qos& Liveliness(dds_liveliness_kind_t kind, int64_t lease_ns);
  Qos& UserData(const std::string& data);
  Qos& ResourceLimits(int32_t max_samples, int32_t max_instances, int32_t max_samples_per_instance);

 private:
  dds_qos_t* qos_;
};

// The name of a QoS policy as DDS spells it ("DURABILITY", "RELIABILITY",
// ...), e.g. for dds_get_requested_incompatible_qos_status's last_policy_id;
// "policy <id>" for an id it does not know.
std::string QosPolicyName(dds_qos_policy_id_t id);

// A writer that a reader found but cannot match because of its QoS.
struct IncompatibleQos {
  uint32_t total_count = 0;  // incompatible writers seen so far
  std::string last_policy;   // QosPolicyName of the last one's offending policy
};
// Reads (and so resets) `reader`'s requested-incompatible-QoS status: the
// latest mismatch when a writer was refused since the last call, else nullopt.
std::optional<IncompatibleQos> NewRequestedIncompatibleQos(dds_entity_t reader);

namespace profile {
// Sensor streams (RockPose, BucketState, GroundTruth, ArmFeedback): reliable,
// keep-last `depth` (short: a consumer wants the newest), volatile.
Qos Sensor(int32_t depth = 8);
// Commands (BucketCommand, ArmSetpoint): reliable, keep-last 16, volatile: a
// command that arrives late is refused by its age, never replayed to a late joiner.
Qos Command();
// Status and metadata (ModelStatus, ControllerState, RockEstimate,
// EpisodeEvent): reliable, transient-local keep-last `depth` per instance so
// late joiners see the current state.
Qos Status(int32_t depth = 1);
// Request/reply topics: reliable, keep-last `depth` per client instance
// (client id is the key), so one client's burst cannot push out another's.
Qos RpcRequest(int32_t depth = 256);
Qos RpcReply(int32_t depth = 256);
// The recorder's readers: reliable, keep-last `depth`, so nothing a rig
// publishes is overwritten before the recorder takes it.
Qos Recorder(int32_t depth = 4096);
}  // namespace profile

}  // namespace rockex::dds
