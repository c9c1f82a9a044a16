#include "dds/participant.h"

#include <dds/ddsrt/log.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

#include "dds/error.h"
#include "dds/qos.h"
#include "security/check.h"
#include "security/identity.h"
#include "util/cli.h"

namespace rockex::dds {
namespace {

// Cyclone reports configuration problems through its log; keep the first
// error line so the exception (and the service's one-line error) says why.
struct LogCapture {
  std::mutex mutex;
  std::string first_error;
};
LogCapture& Capture() {
  static LogCapture capture;
  return capture;
}
void CaptureSink(void*, const dds_log_data_t* data) {
  auto& c = Capture();
  std::lock_guard lock(c.mutex);
  if (c.first_error.empty() && data->message != nullptr) {
    std::string line(data->message, data->size);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    c.first_error = line;
  }
}

std::string NormaliseConfig(const std::string& config) {
  if (config.empty() || config.front() == '<' || config.rfind("file:", 0) == 0) return config;
  if (std::filesystem::exists(config)) return "file://" + std::filesystem::absolute(config).string();
  throw ConfigError("Cyclone DDS config '" + config + "' is neither XML, a file URI nor an existing file",
                    DDS_RETCODE_BAD_PARAMETER);
}

// A domain can be created once per process; later participants reuse it,
// and the last one to go deletes it (Participant::domain_). An explicit
// domain is not deleted with its participants: left to the end of the
// process, its threads still run when OpenSSL's exit handler frees its
// locks, and under DDS Security the next handshake or decryption then
// crashes the process at exit (seen across network namespaces, where the
// config is always given).
std::mutex domains_mutex;
std::map<int, std::weak_ptr<const dds_entity_t>> domains;

// The dds.sec.* properties of an identity (Cyclone's DDS Security plugins,
// shipped with libddsc; library names resolve without a path).
void SetSecurityProperties(dds_qos_t* qos, const security::IdentityFiles& f) {
  auto file = [](const std::filesystem::path& p) { return "file:" + p.string(); };
  dds_qset_prop(qos, "dds.sec.auth.library.path", "dds_security_auth");
  dds_qset_prop(qos, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(qos, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(qos, "dds.sec.auth.identity_ca", file(f.identity_ca).c_str());
  dds_qset_prop(qos, "dds.sec.auth.identity_certificate", file(f.certificate).c_str());
  dds_qset_prop(qos, "dds.sec.auth.private_key", file(f.private_key).c_str());
  dds_qset_prop(qos, "dds.sec.crypto.library.path", "dds_security_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(qos, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(qos, "dds.sec.access.library.path", "dds_security_ac");
  dds_qset_prop(qos, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(qos, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(qos, "dds.sec.access.permissions_ca", file(f.permissions_ca).c_str());
  dds_qset_prop(qos, "dds.sec.access.governance", file(f.governance).c_str());
  dds_qset_prop(qos, "dds.sec.access.permissions", file(f.permissions).c_str());
  // The revocation list (`rockex security revoke`): Cyclone checks this
  // participant's own certificate and every peer's against it.
  std::error_code ec;
  if (std::filesystem::is_regular_file(f.crl, ec)) {
    dds_qset_prop(qos, "org.eclipse.cyclonedds.sec.auth.crl", file(f.crl).c_str());
  }
}

}  // namespace

std::optional<SecurityIdentity> ProcessSecurity() {
  const util::Invocation& inv = util::CurrentInvocation();
  if (inv.security_dir.empty()) return std::nullopt;
  if (!inv.identity.empty()) return SecurityIdentity{inv.security_dir, inv.identity};
  const auto id = security::IdentityFor(inv.program, inv.command, inv.rig);
  if (!id) {
    throw SecurityError("DDS Security: " + inv.program + " has no identity of its own in " + inv.security_dir +
                        "; fix: set ROCKEX_IDENTITY to one of " + inv.security_dir + "/identities (e.g. observer)");
  }
  return SecurityIdentity{inv.security_dir, *id};
}

Participant::Participant(int domain_id, const std::string& config) : domain_id_(domain_id) {
  Create(config, ProcessSecurity());
}

Participant::Participant(int domain_id, const std::string& config, const std::optional<SecurityIdentity>& security)
    : domain_id_(domain_id) {
  Create(config, security);
}

void Participant::Create(const std::string& config, const std::optional<SecurityIdentity>& security) {
  const int domain_id = domain_id_;
  Qos qos;
  if (security) {
    const security::IdentityFiles files = security::FilesOf(security->dir, security->identity);
    const std::string problem = security::CheckIdentity(security->dir, security->identity, files, domain_id);
    if (!problem.empty()) throw SecurityError(problem);
    SetSecurityProperties(qos.get(), files);
    identity_ = security->identity;
    SetSecurityContext(security->identity, (files.permissions.parent_path() / "permissions.xml").string());
  }
  const bool env_config = std::getenv("CYCLONEDDS_URI") != nullptr;
  {
    std::lock_guard lock(Capture().mutex);
    Capture().first_error.clear();
  }
  dds_set_log_sink(CaptureSink, nullptr);
  auto restore = [] { dds_set_log_sink(nullptr, nullptr); };
  auto reason = [](const char* fallback) {
    std::lock_guard lock(Capture().mutex);
    return Capture().first_error.empty() ? std::string(fallback) : Capture().first_error;
  };
  if (!config.empty()) {
    const std::string normalised = NormaliseConfig(config);
    std::lock_guard lock(domains_mutex);
    domain_ = domains[domain_id].lock();
    if (!domain_) {
      const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(domain_id), normalised.c_str());
      if (d < 0) {
        restore();
        throw ConfigError("invalid Cyclone DDS config (" + reason("rejected") + ")", d);
      }
      domain_ = std::shared_ptr<const dds_entity_t>(new dds_entity_t(d), [domain_id](const dds_entity_t* e) {
        std::lock_guard lock(domains_mutex);
        dds_delete(*e);
        if (auto it = domains.find(domain_id); it != domains.end() && it->second.expired()) domains.erase(it);
        delete e;
      });
      domains[domain_id] = domain_;
    }
  }
  const dds_entity_t p =
      dds_create_participant(static_cast<dds_domainid_t>(domain_id), security ? qos.get() : nullptr, nullptr);
  restore();
  if (p < 0 && security) {
    throw SecurityError("DDS Security (identity " + security->identity + "): Cyclone refused the participant on domain " +
                        std::to_string(domain_id) + " (" + reason("no detail") + "); fix: `rockex security check --out " +
                        security->dir + " --identity " + security->identity + " --domain " +
                        std::to_string(domain_id) + "` says which file");
  }
  if (p < 0) {
    if (env_config && config.empty()) {
      throw ConfigError("invalid Cyclone DDS config from CYCLONEDDS_URI (" + reason("rejected") + ")", p);
    }
    throw DdsError("creating participant on domain " + std::to_string(domain_id) + " (" +
                       reason("no detail") + ")",
                   p);
  }
  participant_ = Entity(p);
  if (security) spdlog::info("DDS Security: identity {} on domain {} ({})", identity_, domain_id, security->dir);
}

}  // namespace rockex::dds
