#include "security/identity.h"

#include <array>

namespace rockex::security {
namespace {
constexpr std::array<std::string_view, 6> kRigServices = {"rig_sim",   "arm_driver", "mocap_bridge",
                                                          "estimator", "optimizer",  "recorder"};
constexpr std::array<std::string_view, 4> kOperatorCommands = {"campaign", "learn", "reproduce", "replay"};
constexpr std::array<std::string_view, 4> kObserverCommands = {"echo", "topics", "mcap", "model-info"};

template <std::size_t N>
bool In(const std::array<std::string_view, N>& names, std::string_view name) {
  for (auto n : names) {
    if (n == name) return true;
  }
  return false;
}
}  // namespace

std::optional<std::string> IdentityFor(std::string_view program, std::string_view command, std::string_view rig) {
  if (const auto slash = program.rfind('/'); slash != std::string_view::npos) program.remove_prefix(slash + 1);
  if (program.rfind("rockex-", 0) == 0) {
    const std::string_view service = program.substr(7);
    if (service == "model_server") return std::string("compute/model_server");
    if (service == "foxglove_bridge") return std::string("observer");
    if (In(kRigServices, service)) return std::string(rig) + "/" + std::string(service);
    return std::nullopt;
  }
  if (program != "rockex") return std::nullopt;
  // collect is the one CLI command that moves an arm: its own identity
  // (policy.h), so the operator's (campaigns, the console) needs no
  // BucketCommand permission.
  if (command == "collect") return std::string("collector");
  if (In(kOperatorCommands, command)) return std::string("operator");
  if (In(kObserverCommands, command)) return std::string("observer");
  if (command.rfind("bench", 0) == 0) return std::string("bench");
  return std::string("operator");  // predict, estimate, ...: the operator's console
}

std::string FileStem(const std::string& identity) {
  std::string s = identity;
  for (char& c : s) {
    if (c == '/') c = '.';
  }
  return s;
}

IdentityFiles FilesOf(const std::filesystem::path& dir, const std::string& identity) {
  const auto id = dir / "identities" / FileStem(identity);
  return {dir / "identity_ca.pem", id / "identity.pem", id / "identity.key",
          dir / "permissions_ca.pem", dir / "governance.p7s", id / "permissions.p7s", dir / "identity_ca.crl.pem"};
}

}  // namespace rockex::security
