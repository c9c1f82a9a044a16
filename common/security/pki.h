// The PKI of a rockex deployment on disk (`rockex security init`): an
// identity CA, a permissions CA, one identity (EC P-256 key and
// certificate) per service instance, the governance document and one
// permissions document per identity, both S/MIME-signed by the permissions
// CA as Cyclone's access-control plugin verifies them. OpenSSL does the
// cryptography; private keys are written 0600, the CA keys under DIR/ca
// (0700), which stays on the machine that made the PKI.
//
//   DIR/identity_ca.pem  DIR/permissions_ca.pem  DIR/governance.{xml,p7s}
//   DIR/pki.json                    rigs, domains, protection (for `rotate`), revoked serials
//   DIR/identity_ca.crl.pem         the certificate revocation list (`revoke`)
//   DIR/ca/{identity,permissions}_ca.key
//   DIR/identities/<rig>.<service>/{identity.pem,identity.key,permissions.{xml,p7s}}
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "security/policy.h"

namespace rockex::security {

struct PkiOptions {
  std::filesystem::path out;
  std::vector<std::string> rigs;
  DomainRange domains;
  Protection protection = Protection::kEncrypt;
  int valid_days = 365;  // identity certificates and permissions
};

// Creates the whole PKI in `out` (which must not hold one yet). Returns the
// identities made. Throws std::runtime_error naming the file on failure.
std::vector<std::string> InitPki(const PkiOptions& options);

// A new key, certificate and permissions for `identity` (or every identity
// of rig `identity` when it is a rig id), signed by DIR's CAs: the old
// certificate keeps working until it expires, unless it is removed from the
// hosts. `valid_from_days` < 0 backdates (an already expired certificate:
// tests). Returns the identities reissued.
std::vector<std::string> Reissue(const std::filesystem::path& dir, const std::string& identity_or_rig, int valid_days,
                                 int valid_from_days = 0);

// Revokes the current certificate of `identity` (or of every identity of
// rig `identity`): its serial joins pki.json's "revoked" list and
// DIR/identity_ca.crl.pem, the certificate revocation list signed by the
// identity CA that every participant gives Cyclone
// (org.eclipse.cyclonedds.sec.auth.crl): a peer holding the new list refuses
// the revoked certificate in the handshake, and a host holding it refuses to
// start with it (check.h). Copy the list to every host and restart their
// services (Cyclone reads it when a participant is created); `rotate` then
// gives the identity a new certificate. Returns the identities revoked now
// (one already revoked is not listed twice).
std::vector<std::string> Revoke(const std::filesystem::path& dir, const std::string& identity_or_rig);

// The options `dir` was made with (DIR/pki.json).
PkiOptions LoadPkiOptions(const std::filesystem::path& dir);

// S/MIME (clear-signed, text) signature of `text` by the PEM cert/key, as
// `openssl smime -sign -text` writes it.
std::string SignSmime(const std::string& text, const std::filesystem::path& cert, const std::filesystem::path& key);

}  // namespace rockex::security
