// What each rockex identity may publish and subscribe, per DDS partition
// (least privilege), and the governance and permissions documents that say
// so to Cyclone's access-control plugin. Plain text, no cryptography (the
// documents are signed by pki.h).
//
// The rules, for every rig R of the PKI (partition rig/R) and partition
// "model":
//   R/optimizer      the only writer of BucketCommand in rig/R (besides
//                    `collector`, below); ControllerState; reads its estimate,
//                    the bucket, episodes; a Predict client
//   R/arm_driver     reads BucketCommand, writes BucketState; ArmSetpoint
//                    to and ArmFeedback from rig_sim
//   R/rig_sim        ArmFeedback, GroundTruth, SoilProfile, EpisodeEvent,
//                    answers SimReset
//   R/mocap_bridge   writes RockPose
//   R/estimator      reads poses, bucket, commands, episodes; writes
//                    RockEstimate; a Predict client
//   R/recorder       reads every topic of rig/R, writes nothing
//   compute/model_server  answers Predict and ModelReload, writes ModelStatus
//   operator         SimReset requests and EpisodeEvent on every rig;
//                    ModelReload and Predict requests; reads all; no
//                    BucketCommand: a campaign quiesces a rig by END and
//                    waiting for rest (cli/rig_session.h), not by STOP
//   collector        `rockex collect`: BucketCommand (its own moves, STOP,
//                    CLEAR_FAULT), SimReset requests and EpisodeEvent on
//                    every rig; reads the rigs
//   observer         reads every topic of every rig and of "model"
//   bench            the benchmarks' Echo rpc (partition "bench") and Predict
// Each permissions document is one allow rule listing these criteria with
// their partitions, then <default>DENY</default>: no rule without
// partitions (that would mean the default partition only), no deny rule
// ahead of an allow.
#pragma once

#include <string>
#include <vector>

namespace rockex::security {

struct Grant {
  std::vector<std::string> partitions;
  std::vector<std::string> publish;    // topic names ("*": all)
  std::vector<std::string> subscribe;
};

struct Role {
  std::string identity;     // "rig1/optimizer"
  std::string summary;      // one line: what it may do
  std::vector<Grant> grants;
};

// Every identity of a PKI for `rigs` (rig ids: letters, digits, '_', '-').
// Throws std::invalid_argument on an empty list or a bad rig id.
std::vector<Role> Roles(const std::vector<std::string>& rigs);

struct DomainRange {
  int min = 0, max = 0;  // inclusive, 0..230 (Cyclone's access control refuses 231 and 232)
};
// "5" or "5-9"; throws std::invalid_argument.
DomainRange ParseDomains(const std::string& text);

// data/metadata protection of every topic: ENCRYPT (AES-GCM + MAC) or SIGN
// (MAC only, the payload in clear: a latency-sensitive setup).
enum class Protection { kEncrypt, kSign };
Protection ParseProtection(const std::string& text);  // "encrypt" | "sign"
const char* ToString(Protection p);

// Discovery and liveliness encrypted, unauthenticated participants refused,
// read and write access control on every topic.
std::string GovernanceXml(const DomainRange& domains, Protection protection);

// `subject`: the identity certificate's subject in RFC 2253 form (no spaces
// after commas), exactly as Cyclone compares it. Times: "YYYY-MM-DDTHH:MM:SS" UTC.
std::string PermissionsXml(const Role& role, const std::string& subject, const DomainRange& domains,
                           const std::string& not_before, const std::string& not_after);

// Whether `role` may publish (or subscribe to) `topic` in `partition`.
bool Allows(const Role& role, const std::string& topic, const std::string& partition, bool publish);

}  // namespace rockex::security
