// The checks a secure participant's files get before Cyclone sees them, so
// that a bad PKI is one line naming the file and the fix ("certificate
// .../identity.pem of rig1/optimizer expired on 2026-12-21 08:00 UTC; fix:
// ...") rather than a Cyclone return code: present and readable, the
// certificate signed by the identity CA and valid now, the key its own and
// 0600, not in the identity CA's revocation list (when there is one, signed
// by that CA), governance and permissions signed by the permissions CA (not edited
// since), covering the domain, the permissions naming the certificate's
// subject and valid now.
#pragma once

#include <filesystem>
#include <string>

#include "security/identity.h"

namespace rockex::security {

// "" when `files` can be used by `identity` on `domain`; else the one line.
// `dir` is the PKI directory as the user gave it (for the fix commands).
std::string CheckIdentity(const std::filesystem::path& dir, const std::string& identity, const IdentityFiles& files,
                          int domain);

// Verifies an S/MIME document against a CA certificate; the signed text on
// success, "" (and `why`) otherwise.
std::string VerifySmime(const std::filesystem::path& document, const std::filesystem::path& ca, std::string& why);

}  // namespace rockex::security
