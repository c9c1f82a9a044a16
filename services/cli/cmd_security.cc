// rockex-cli-requires: rockex_dds rockex_security
// `rockex security init|rotate|revoke|check|show`: the DDS Security PKI of a
// deployment (common/security): make it, reissue one identity or one rig's,
// check an identity's files as a service would before it starts, list what
// each identity may do.
#include <cstdio>
#include <iostream>
#include <sstream>

#include "cli/command.h"
#include "security/check.h"
#include "security/identity.h"
#include "security/pki.h"
#include "security/policy.h"

namespace {
using namespace rockex;

struct SecurityArgs {
  std::string out;
  std::string rigs;
  std::string domains;  // "5-9"; empty: --domain
  std::string protection = "encrypt";
  std::string identity;
  int days = 365;
  int valid_from_days = 0;
};

std::vector<std::string> SplitComma(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

int Init(const SecurityArgs& a, const util::CommonOptions& common) {
  security::PkiOptions o;
  o.out = a.out;
  o.rigs = SplitComma(a.rigs);
  o.domains = a.domains.empty() ? security::DomainRange{common.domain, common.domain} : security::ParseDomains(a.domains);
  o.protection = security::ParseProtection(a.protection);
  o.valid_days = a.days;
  const auto made = security::InitPki(o);
  std::printf("PKI in %s: %zu identities, domain %d-%d, data %s; keep %s/ca on this machine\n", a.out.c_str(),
              made.size(), o.domains.min, o.domains.max, security::ToString(o.protection), a.out.c_str());
  for (const auto& id : made) std::printf("  %s\n", id.c_str());
  return 0;
}

int Rotate(const SecurityArgs& a) {
  const auto done = security::Reissue(a.out, a.identity, a.days, a.valid_from_days);
  for (const auto& id : done) {
    std::printf("reissued %s (%s)\n", id.c_str(),
                (std::filesystem::path(a.out) / "identities" / security::FileStem(id)).c_str());
  }
  return 0;
}

int RevokeCmd(const SecurityArgs& a) {
  const auto done = security::Revoke(a.out, a.identity);
  const auto crl = std::filesystem::path(a.out) / "identity_ca.crl.pem";
  if (done.empty()) std::printf("nothing new to revoke for %s (already in %s)\n", a.identity.c_str(), crl.c_str());
  for (const auto& id : done) std::printf("revoked %s's current certificate\n", id.c_str());
  std::printf("copy %s to every host (beside identity_ca.pem) and restart their services: a peer refuses a revoked "
              "certificate once it has the list; `rockex security rotate --identity %s` issues a new one\n",
              crl.c_str(), a.identity.c_str());
  return 0;
}

int CheckCmd(const SecurityArgs& a, const util::CommonOptions& common) {
  std::vector<std::string> ids;
  if (!a.identity.empty()) {
    ids.push_back(a.identity);
  } else {
    for (const auto& r : security::Roles(security::LoadPkiOptions(a.out).rigs)) ids.push_back(r.identity);
  }
  int bad = 0;
  for (const auto& id : ids) {
    const std::string problem = security::CheckIdentity(a.out, id, security::FilesOf(a.out, id), common.domain);
    if (problem.empty()) {
      std::printf("ok %s (domain %d)\n", id.c_str(), common.domain);
    } else {
      std::printf("%s\n", problem.c_str());
      ++bad;
    }
  }
  return bad == 0 ? 0 : 1;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " ") + x;
  return s.empty() ? "-" : s;
}

int Show(const SecurityArgs& a) {
  const auto rigs = a.out.empty() ? SplitComma(a.rigs) : security::LoadPkiOptions(a.out).rigs;
  for (const auto& r : security::Roles(rigs)) {
    std::printf("%s: %s\n", r.identity.c_str(), r.summary.c_str());
    for (const auto& g : r.grants) {
      std::printf("  in %s\n    publish   %s\n    subscribe %s\n", Join(g.partitions).c_str(), Join(g.publish).c_str(),
                  Join(g.subscribe).c_str());
    }
  }
  return 0;
}

const cli::Registrar kSecurity{
    "security", "DDS Security PKI: init, rotate or revoke an identity, check one, show the permissions",
    [](CLI::App& sub, const util::CommonOptions& common) -> cli::RunFn {
      auto a = std::make_shared<SecurityArgs>();
      sub.require_subcommand(1);
      CLI::App* init = sub.add_subcommand(
          "init", "create CAs, one identity per service instance, signed governance and permissions (--domain D)");
      init->add_option("--out", a->out, "PKI directory (new)")->required();
      init->add_option("--rigs", a->rigs, "rig ids, comma-separated (rig1,rig2)")->required();
      init->add_option("--domains", a->domains, "a domain range like 5-9 instead of --domain");
      init->add_option("--protection", a->protection,
                       "data protection of every topic: encrypt (default) | sign (MAC only: latency-sensitive setups)")
          ->check(CLI::IsMember({"encrypt", "sign"}));
      init->add_option("--days", a->days, "validity of identities and permissions (days)")
          ->check(CLI::Range(1, 36500))
          ->capture_default_str();
      CLI::App* rotate = sub.add_subcommand(
          "rotate", "new key, certificate and permissions for one identity (rig1/optimizer) or all of one rig (rig1)");
      rotate->add_option("--out", a->out, "PKI directory")->required();
      rotate->add_option("--identity", a->identity, "identity or rig id")->required();
      rotate->add_option("--days", a->days, "validity (days)")->check(CLI::Range(1, 36500))->capture_default_str();
      rotate->add_option("--valid-from-days", a->valid_from_days,
                         "start of validity relative to now (days; negative backdates, e.g. to test expiry)");
      CLI::App* revoke = sub.add_subcommand(
          "revoke", "put the current certificate of one identity (rig1/optimizer) or of all of one rig (rig1) in the "
                    "revocation list identity_ca.crl.pem");
      revoke->add_option("--out", a->out, "PKI directory")->required();
      revoke->add_option("--identity", a->identity, "identity or rig id")->required();
      CLI::App* check = sub.add_subcommand(
          "check", "check identities' files as a service does before it starts (--domain D); exit 1 on a problem");
      check->add_option("--out", a->out, "PKI directory")->required();
      check->add_option("--identity", a->identity, "one identity (default: all of the PKI)");
      CLI::App* show = sub.add_subcommand("show", "what each identity may publish and subscribe, per partition");
      show->add_option("--out", a->out, "PKI directory");
      show->add_option("--rigs", a->rigs, "rig ids, without a PKI");
      return [=, &common]() -> int {
        try {
          if (init->parsed()) return Init(*a, common);
          if (rotate->parsed()) return Rotate(*a);
          if (revoke->parsed()) return RevokeCmd(*a);
          if (check->parsed()) return CheckCmd(*a, common);
          if (show->parsed()) return Show(*a);
        } catch (const std::invalid_argument& e) {
          std::cerr << "rockex security: error: " << e.what() << "\n";
          return util::kUsageError;
        }
        return util::kUsageError;
      };
    }};

}  // namespace
