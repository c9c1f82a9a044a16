#include "security/check.h"

#include <sys/stat.h>

#include <ctime>
#include <memory>
#include <regex>

#include "security/libcrypto.h"

namespace rockex::security {
namespace fs = std::filesystem;
#if ROCKEX_HAVE_LIBCRYPTO
namespace {

using Cert = Ptr<X509>;
using Bio = Ptr<BIO>;
using Store = Ptr<X509_STORE>;

std::string OpenSslError() {
  const unsigned long e = ERR_get_error();
  ERR_clear_error();
  if (e == 0) return "no detail";
  char buf[256];
  ERR_error_string_n(e, buf, sizeof buf);
  return buf;
}

Cert ReadCert(const fs::path& p) {
  Bio b(BIO_new_file(p.c_str(), "r"));
  if (!b) return nullptr;
  return Cert(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
}

std::string Subject(X509* cert) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string When(const ASN1_TIME* t) {
  struct tm tm {};
  if (!ASN1_TIME_to_tm(t, &tm)) return "?";
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M UTC", &tm);
  return buf;
}

// The [min, max] domain ranges of a governance or permissions text.
bool CoversDomain(const std::string& xml, int domain, std::string& ranges) {
  static const std::regex range(R"(<min>\s*(\d+)\s*</min>\s*<max>\s*(\d+)\s*</max>)");
  static const std::regex single(R"(<id>\s*(\d+)\s*</id>)");
  bool covered = false;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), range); it != std::sregex_iterator(); ++it) {
    const int lo = std::stoi((*it)[1]), hi = std::stoi((*it)[2]);
    ranges += (ranges.empty() ? "" : ", ") + std::to_string(lo) + (lo == hi ? "" : "-" + std::to_string(hi));
    covered = covered || (lo <= domain && domain <= hi);
  }
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), single); it != std::sregex_iterator(); ++it) {
    const int id = std::stoi((*it)[1]);
    ranges += (ranges.empty() ? "" : ", ") + std::to_string(id);
    covered = covered || id == domain;
  }
  return covered;
}

std::string Tag(const std::string& xml, const std::string& tag) {
  const auto a = xml.find("<" + tag + ">");
  const auto b = xml.find("</" + tag + ">");
  if (a == std::string::npos || b == std::string::npos || b < a) return {};
  std::string v = xml.substr(a + tag.size() + 2, b - a - tag.size() - 2);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.front()))) v.erase(v.begin());
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.pop_back();
  return v;
}

// "2036-12-22T08:05:00" (UTC) -> time_t; -1 when malformed.
std::time_t ParseIso(const std::string& s) {
  struct tm tm {};
  if (strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &tm) == nullptr) return -1;
  return timegm(&tm);
}

}  // namespace

std::string VerifySmime(const fs::path& document, const fs::path& ca_path, std::string& why) {
  Bio in(BIO_new_file(document.c_str(), "r"));
  if (!in) {
    why = "cannot be read";
    return {};
  }
  BIO* content = nullptr;
  Ptr<PKCS7> p7(SMIME_read_PKCS7(in.get(), &content));
  Bio content_owner(content);
  if (!p7) {
    why = "is not an S/MIME signed document (" + OpenSslError() + ")";
    return {};
  }
  Cert ca = ReadCert(ca_path);
  if (!ca) {
    why = "cannot be checked: " + ca_path.string() + " is not a certificate";
    return {};
  }
  Store store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), ca.get());
  Bio out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    why = "does not verify against " + ca_path.string() + " (" + OpenSslError() + ")";
    return {};
  }
  char* data = nullptr;
  const long n = BIO_get_mem_data(out.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string CheckIdentity(const fs::path& dir, const std::string& identity, const IdentityFiles& f, int domain) {
  if (!HaveCrypto()) return {};  // Cyclone's own checks still apply
  const std::string id = "identity " + identity;
  const std::string reissue = "fix: `rockex security rotate --out " + dir.string() + " --identity " + identity +
                              "` on the PKI host and copy " + (dir / "identities" / FileStem(identity)).string() +
                              " to this host";
  for (const fs::path& p : {f.identity_ca, f.certificate, f.private_key, f.permissions_ca, f.governance, f.permissions}) {
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      return "DDS Security (" + id + "): " + p.string() + " is missing; fix: make the PKI with `rockex security init --out " +
             dir.string() + " --rigs ...` (it must list this rig) and copy it to this host";
    }
  }
  struct stat st {};
  if (::stat(f.private_key.c_str(), &st) == 0 && (st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%03o", st.st_mode & 0777);
    return "DDS Security (" + id + "): private key " + f.private_key.string() + " is readable by others (mode " + mode +
           "); fix: chmod 600 " + f.private_key.string();
  }
  Cert cert = ReadCert(f.certificate);
  if (!cert) return "DDS Security (" + id + "): " + f.certificate.string() + " is not a PEM certificate; " + reissue;
  Cert ca = ReadCert(f.identity_ca);
  if (!ca) return "DDS Security (" + id + "): " + f.identity_ca.string() + " is not a PEM certificate; fix: copy identity_ca.pem from the PKI host";
  if (X509_cmp_current_time(X509_get0_notAfter(cert.get())) <= 0) {
    return "DDS Security (" + id + "): certificate " + f.certificate.string() + " expired on " +
           When(X509_get0_notAfter(cert.get())) + "; " + reissue;
  }
  if (X509_cmp_current_time(X509_get0_notBefore(cert.get())) >= 0) {
    return "DDS Security (" + id + "): certificate " + f.certificate.string() + " is not valid before " +
           When(X509_get0_notBefore(cert.get())) + " (is this host's clock right?); " + reissue;
  }
  {
    Store store(X509_STORE_new());
    X509_STORE_add_cert(store.get(), ca.get());
    Ptr<X509_STORE_CTX> ctx(X509_STORE_CTX_new());
    X509_STORE_CTX_init(ctx.get(), store.get(), cert.get(), nullptr);
    if (X509_verify_cert(ctx.get()) != 1) {
      return "DDS Security (" + id + "): certificate " + f.certificate.string() + " is not signed by the identity CA " +
             f.identity_ca.string() + " (" + X509_verify_cert_error_string(X509_STORE_CTX_get_error(ctx.get())) +
             "; from another PKI?); " + reissue;
    }
  }
  std::error_code crl_ec;
  if (fs::is_regular_file(f.crl, crl_ec)) {
    Bio b(BIO_new_file(f.crl.c_str(), "r"));
    Ptr<X509_CRL> crl(b ? PEM_read_bio_X509_CRL(b.get(), nullptr, nullptr, nullptr) : nullptr);
    const std::string recopy = "fix: copy identity_ca.crl.pem from the PKI host again (`rockex security revoke` "
                               "writes it there)";
    if (!crl) {
      ERR_clear_error();
      return "DDS Security (" + id + "): " + f.crl.string() + " is not a PEM certificate revocation list; " + recopy;
    }
    if (X509_CRL_verify(crl.get(), X509_get0_pubkey(ca.get())) != 1) {
      ERR_clear_error();
      return "DDS Security (" + id + "): revocation list " + f.crl.string() + " is not signed by the identity CA " +
             f.identity_ca.string() + " (edited, or from another PKI?); " + recopy;
    }
    X509_REVOKED* entry = nullptr;
    if (X509_CRL_get0_by_serial(crl.get(), &entry, X509_get_serialNumber(cert.get())) == 1) {
      return "DDS Security (" + id + "): certificate " + f.certificate.string() + " was revoked on " +
             When(X509_REVOKED_get0_revocationDate(entry)) + " (listed in " + f.crl.string() + "); " + reissue;
    }
  }
  {
    Bio b(BIO_new_file(f.private_key.c_str(), "r"));
    Ptr<EVP_PKEY> key(
        b ? PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr) : nullptr);
    if (!key || X509_check_private_key(cert.get(), key.get()) != 1) {
      ERR_clear_error();
      return "DDS Security (" + id + "): private key " + f.private_key.string() + " does not belong to certificate " +
             f.certificate.string() + " (copied from two rotations?); " + reissue;
    }
  }
  std::string why;
  const std::string gov = VerifySmime(f.governance, f.permissions_ca, why);
  if (gov.empty()) {
    return "DDS Security (" + id + "): governance " + f.governance.string() + " " + why +
           " (edited after signing, or from another PKI?); fix: regenerate the PKI (`rockex security init`) and copy "
           "governance.p7s and permissions_ca.pem together; never edit a signed document";
  }
  std::string ranges;
  if (!CoversDomain(gov, domain, ranges)) {
    return "DDS Security (" + id + "): governance " + f.governance.string() + " covers domain " + ranges +
           ", not domain " + std::to_string(domain) + "; fix: run with a --domain in " + ranges +
           " or make the PKI with `rockex security init --domain " + std::to_string(domain) + "`";
  }
  const std::string perm = VerifySmime(f.permissions, f.permissions_ca, why);
  if (perm.empty()) {
    return "DDS Security (" + id + "): permissions " + f.permissions.string() + " " + why +
           " (edited after signing, or from another PKI?); " + reissue + "; never edit a signed document";
  }
  const std::string subject = Tag(perm, "subject_name"), actual = Subject(cert.get());
  if (subject != actual) {
    return "DDS Security (" + id + "): permissions " + f.permissions.string() + " are for subject '" + subject +
           "' but certificate " + f.certificate.string() + " is '" + actual + "' (another identity's files?); " + reissue;
  }
  ranges.clear();
  if (!CoversDomain(perm, domain, ranges)) {
    return "DDS Security (" + id + "): permissions " + f.permissions.string() + " cover domain " + ranges +
           ", not domain " + std::to_string(domain) + "; fix: make the PKI with `rockex security init --domain " +
           std::to_string(domain) + "`";
  }
  const std::time_t not_after = ParseIso(Tag(perm, "not_after"));
  if (not_after >= 0 && not_after <= std::time(nullptr)) {
    return "DDS Security (" + id + "): permissions " + f.permissions.string() + " expired on " + Tag(perm, "not_after") +
           " UTC; " + reissue;
  }
  return {};
}

#else
std::string VerifySmime(const fs::path&, const fs::path&, std::string& why) {
  why = "cannot be checked: rockex was built without OpenSSL's headers";
  return {};
}
std::string CheckIdentity(const fs::path&, const std::string&, const IdentityFiles&, int) { return {}; }
#endif

}  // namespace rockex::security
