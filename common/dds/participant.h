// A DDS domain participant: domain id and Cyclone configuration from flags
// or the environment (CYCLONEDDS_URI), and its DDS Security identity.
//
// Security is per participant, through QoS properties (dds.sec.auth.*,
// dds.sec.access.*, dds.sec.crypto.*), so several services on one host keep
// separate identities. With `--security DIR` (or ROCKEX_SECURITY) every
// participant of the process authenticates as the process's identity in
// DIR (security/identity.h: by program, subcommand and --rig;
// ROCKEX_IDENTITY names another), after the checks of security/check.h.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "dds/entity.h"

namespace rockex::dds {

// A PKI directory and the identity in it ("rig1/arm_driver").
struct SecurityIdentity {
  std::string dir;
  std::string identity;
};

// The identity this process's participants take (util::CurrentInvocation),
// nullopt when security is off. Throws SecurityError when security is on
// but the program has no identity of its own.
std::optional<SecurityIdentity> ProcessSecurity();

class Participant {
 public:
  // `config` is a Cyclone configuration: inline XML, a file URI
  // ("file:///etc/rockex/cyclone.xml") or a plain path to an existing file.
  // Empty: Cyclone's defaults or CYCLONEDDS_URI. Secure when the process
  // selected security (ProcessSecurity). Throws ConfigError when the
  // configuration cannot be used, SecurityError when the identity's files
  // cannot (one line naming the file and the fix), DdsError on other
  // failures.
  explicit Participant(int domain_id = 0, const std::string& config = {});
  // As above with the identity given: nullopt is a plain participant
  // whatever the process selected (a benchmark's baseline).
  Participant(int domain_id, const std::string& config, const std::optional<SecurityIdentity>& security);
  dds_entity_t get() const { return participant_.get(); }
  int domain_id() const { return domain_id_; }
  // "" for a plain participant.
  const std::string& identity() const { return identity_; }

 private:
  void Create(const std::string& config, const std::optional<SecurityIdentity>& security);

  int domain_id_;
  std::string identity_;
  // The explicit domain of a given config, shared by this process's
  // participants on it and deleted with the last (declared before
  // participant_, so the participant goes first).
  std::shared_ptr<const dds_entity_t> domain_;
  Entity participant_;
};

}  // namespace rockex::dds
