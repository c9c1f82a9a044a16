// Which DDS Security identity a rockex process uses, and where that
// identity's files are in a PKI directory made by `rockex security init`.
//
// Identity names (one per service instance; policy.h says what each may do):
//   compute/model_server                     the model server (any host)
//   <rig>/rig_sim, <rig>/arm_driver, <rig>/mocap_bridge,
//   <rig>/estimator, <rig>/optimizer, <rig>/recorder   one rig's services
//   operator                                 campaign, collect, learn, reproduce
//   observer                                 echo, topics, the Foxglove bridge (read only)
//   bench                                    bench rpc / bench-control clients
// A process picks its name from its program ("rockex-arm_driver" ->
// arm_driver), the rockex subcommand for the CLI, and --rig.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace rockex::security {

// The files of one identity, as Cyclone's dds.sec.* properties want them.
struct IdentityFiles {
  std::filesystem::path identity_ca;     // DIR/identity_ca.pem
  std::filesystem::path certificate;     // DIR/identities/<id>/identity.pem
  std::filesystem::path private_key;     // DIR/identities/<id>/identity.key (0600)
  std::filesystem::path permissions_ca;  // DIR/permissions_ca.pem
  std::filesystem::path governance;      // DIR/governance.p7s
  std::filesystem::path permissions;     // DIR/identities/<id>/permissions.p7s
  std::filesystem::path crl;             // DIR/identity_ca.crl.pem (optional: a PKI older than `revoke` has none)
};

// The identity of `program` (argv[0] or its basename) running `command`
// (the rockex subcommand, "" for a service) on `rig`; nullopt when the
// program has no identity of its own (a test helper: it must be named).
std::optional<std::string> IdentityFor(std::string_view program, std::string_view command, std::string_view rig);

// "rig1/arm_driver" -> "rig1.arm_driver": the identity's directory name and
// certificate common name (a '/' in a CN or a path would be ambiguous).
std::string FileStem(const std::string& identity);

IdentityFiles FilesOf(const std::filesystem::path& dir, const std::string& identity);

}  // namespace rockex::security
