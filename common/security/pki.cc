#include "security/pki.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <ctime>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "security/identity.h"
#include "security/libcrypto.h"

namespace rockex::security {
namespace fs = std::filesystem;
namespace {
// DIR/pki.json as written by init (and revoke); one line naming it when it
// cannot be read or parsed.
nlohmann::json ReadPkiJson(const fs::path& dir) {
  std::ifstream f(dir / "pki.json");
  if (!f) throw std::runtime_error("cannot read " + (dir / "pki.json").string() + ": not a PKI made by rockex security init");
  try {
    nlohmann::json j;
    f >> j;
    return j;
  } catch (const std::exception& e) {
    throw std::runtime_error((dir / "pki.json").string() + " is malformed (" + e.what() + ")");
  }
}
}  // namespace
#if ROCKEX_HAVE_LIBCRYPTO
namespace {

using Key = Ptr<EVP_PKEY>;
using Cert = Ptr<X509>;
using Bio = Ptr<BIO>;

[[noreturn]] void Fail(const std::string& what) {
  const unsigned long e = ERR_get_error();
  std::string detail;
  if (e != 0) {
    char buf[256];
    ERR_error_string_n(e, buf, sizeof buf);
    detail = std::string(" (") + buf + ")";
  }
  ERR_clear_error();
  throw std::runtime_error(what + detail);
}

// Writes `bytes` to `path` through a temporary file and a rename, so a host
// reading the PKI never sees half a key; `mode` is set before any byte.
void WriteFile(const fs::path& path, const std::string& bytes, mode_t mode) {
  const fs::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, mode);
  if (fd < 0) throw std::runtime_error("cannot write " + tmp.string());
  ::fchmod(fd, mode);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n <= 0) {
      ::close(fd);
      throw std::runtime_error("cannot write " + tmp.string());
    }
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
  fs::rename(tmp, path);
}

std::string BioText(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

std::string KeyPem(EVP_PKEY* key) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_PrivateKey(b.get(), key, nullptr, nullptr, 0, nullptr, nullptr)) Fail("writing a private key");
  return BioText(b.get());
}

std::string CertPem(X509* cert) {
  Bio b(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_X509(b.get(), cert)) Fail("writing a certificate");
  return BioText(b.get());
}

Key NewKey() {
  Key k(EVP_EC_gen("P-256"));
  if (!k) Fail("generating an EC P-256 key");
  return k;
}

Key ReadKey(const fs::path& path) {
  Bio b(BIO_new_file(path.c_str(), "r"));
  if (!b) Fail("cannot read " + path.string());
  Key k(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!k) Fail(path.string() + " is not a PEM private key");
  return k;
}

Cert ReadCert(const fs::path& path) {
  Bio b(BIO_new_file(path.c_str(), "r"));
  if (!b) Fail("cannot read " + path.string());
  Cert c(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!c) Fail(path.string() + " is not a PEM certificate");
  return c;
}

void AddExt(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* e = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (e == nullptr) Fail(std::string("certificate extension ") + value);
  X509_add_ext(cert, e, -1);
  X509_EXTENSION_free(e);
}

// A certificate for `key` named CN=<cn>,O=rockex, signed by issuer (or
// self-signed when issuer is null), valid from now + from_days for `days`.
Cert MakeCert(const std::string& cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key, bool ca, int from_days,
              int days) {
  Cert c(X509_new());
  X509* x = c.get();
  X509_set_version(x, 2);
  Ptr<BIGNUM> serial(BN_new());
  BN_rand(serial.get(), 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY);
  BN_to_ASN1_INTEGER(serial.get(), X509_get_serialNumber(x));
  const long day = 24L * 3600L;
  X509_gmtime_adj(X509_getm_notBefore(x), from_days * day - 60);
  X509_gmtime_adj(X509_getm_notAfter(x), (static_cast<long>(from_days) + days) * day);
  X509_set_pubkey(x, key);
  X509_NAME* name = X509_get_subject_name(x);
  X509_NAME_add_entry_by_txt(name, "O", MBSTRING_ASC, reinterpret_cast<const unsigned char*>("rockex"), -1, -1, 0);
  X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_ASC, reinterpret_cast<const unsigned char*>(cn.c_str()), -1, -1, 0);
  X509_set_issuer_name(x, issuer != nullptr ? X509_get_subject_name(issuer) : name);
  X509* signer = issuer != nullptr ? issuer : x;
  AddExt(x, signer, NID_basic_constraints, ca ? "critical,CA:TRUE" : "critical,CA:FALSE");
  AddExt(x, signer, NID_key_usage,
         ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "critical,digitalSignature,keyAgreement");
  AddExt(x, signer, NID_subject_key_identifier, "hash");
  if (!X509_sign(x, issuer_key != nullptr ? issuer_key : key, EVP_sha256())) Fail("signing certificate " + cn);
  return c;
}

std::string Subject(X509* cert) {
  Bio b(BIO_new(BIO_s_mem()));
  X509_NAME_print_ex(b.get(), X509_get_subject_name(cert), 0, XN_FLAG_RFC2253);
  return BioText(b.get());
}

std::string IsoTime(const ASN1_TIME* t) {
  struct tm tm {};
  if (!ASN1_TIME_to_tm(t, &tm)) Fail("certificate time");
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

struct Authority {
  Cert identity_ca, permissions_ca;
  Key identity_key, permissions_key;
};

// A certificate's serial number in hex ("" when it has none).
std::string SerialHex(X509* cert) {
  Ptr<BIGNUM> bn(ASN1_INTEGER_to_BN(X509_get_serialNumber(cert), nullptr));
  if (!bn) return {};
  char* hex = BN_bn2hex(bn.get());
  std::string out = hex != nullptr ? hex : "";
  OPENSSL_free(hex);
  return out;
}

// DIR/identity_ca.crl.pem: every serial in pki.json's "revoked", signed by
// the identity CA, valid until the CA expires (a CRL past its nextUpdate
// would make OpenSSL refuse every certificate).
void WriteCrl(const fs::path& dir, const Authority& a, const nlohmann::json& revoked) {
  Ptr<X509_CRL> crl(X509_CRL_new());
  if (!crl || !X509_CRL_set_version(crl.get(), 1) ||
      !X509_CRL_set_issuer_name(crl.get(), X509_get_subject_name(a.identity_ca.get()))) {
    Fail("making the certificate revocation list");
  }
  Ptr<ASN1_TIME> now(X509_gmtime_adj(nullptr, 0));
  if (!now || !X509_CRL_set1_lastUpdate(crl.get(), now.get()) ||
      !X509_CRL_set1_nextUpdate(crl.get(), X509_get0_notAfter(a.identity_ca.get()))) {
    Fail("dating the certificate revocation list");
  }
  for (const auto& r : revoked) {
    BIGNUM* raw = nullptr;
    if (BN_hex2bn(&raw, r.at("serial").get<std::string>().c_str()) == 0) {
      throw std::runtime_error((dir / "pki.json").string() + ": revoked serial '" + r.at("serial").get<std::string>() +
                               "' is not hex");
    }
    Ptr<BIGNUM> bn(raw);
    Ptr<ASN1_INTEGER> serial(BN_to_ASN1_INTEGER(bn.get(), nullptr));
    Ptr<X509_REVOKED> entry(X509_REVOKED_new());
    const long ago = static_cast<long>(std::time(nullptr) - r.value("revoked_at_s", static_cast<std::int64_t>(std::time(nullptr))));
    Ptr<ASN1_TIME> when(X509_gmtime_adj(nullptr, -ago));
    if (!serial || !entry || !when || !X509_REVOKED_set_serialNumber(entry.get(), serial.get()) ||
        !X509_REVOKED_set_revocationDate(entry.get(), when.get()) || !X509_CRL_add0_revoked(crl.get(), entry.get())) {
      Fail("adding a serial to the certificate revocation list");
    }
    entry.release();  // owned by the CRL now
  }
  X509_CRL_sort(crl.get());
  if (!X509_CRL_sign(crl.get(), a.identity_key.get(), EVP_sha256())) Fail("signing the certificate revocation list");
  Bio b(BIO_new(BIO_s_mem()));
  if (!PEM_write_bio_X509_CRL(b.get(), crl.get())) Fail("writing the certificate revocation list");
  WriteFile(dir / "identity_ca.crl.pem", BioText(b.get()), 0644);
}

// The roles of `o` that `which` names: one identity (rig1/optimizer) or
// every identity of a rig (rig1); throws when it names none.
std::vector<Role> RolesNamed(const PkiOptions& o, const std::string& which) {
  std::vector<Role> out;
  for (const auto& r : Roles(o.rigs)) {
    if (r.identity == which || r.identity.rfind(which + "/", 0) == 0) out.push_back(r);
  }
  if (out.empty()) {
    throw std::runtime_error("no identity or rig '" + which + "' in " + (o.out / "pki.json").string() +
                             " (an identity like rig1/optimizer, or a rig id)");
  }
  return out;
}

Authority LoadAuthority(const fs::path& dir) {
  return {ReadCert(dir / "identity_ca.pem"), ReadCert(dir / "permissions_ca.pem"),
          ReadKey(dir / "ca" / "identity_ca.key"), ReadKey(dir / "ca" / "permissions_ca.key")};
}

void Issue(const fs::path& dir, const Authority& a, const Role& role, const DomainRange& domains, int from_days,
           int days) {
  const IdentityFiles f = FilesOf(dir, role.identity);
  fs::create_directories(f.certificate.parent_path());
  Key key = NewKey();
  Cert cert = MakeCert(FileStem(role.identity), key.get(), a.identity_ca.get(), a.identity_key.get(), false,
                       from_days, days);
  const std::string xml = PermissionsXml(role, Subject(cert.get()), domains, IsoTime(X509_get0_notBefore(cert.get())),
                                         IsoTime(X509_get0_notAfter(cert.get())));
  const fs::path xml_path = f.permissions.parent_path() / "permissions.xml";
  WriteFile(xml_path, xml, 0644);
  WriteFile(f.private_key, KeyPem(key.get()), 0600);
  WriteFile(f.certificate, CertPem(cert.get()), 0644);
  WriteFile(f.permissions, SignSmime(xml, dir / "permissions_ca.pem", dir / "ca" / "permissions_ca.key"), 0644);
}

nlohmann::json OptionsJson(const PkiOptions& o) {
  return {{"rigs", o.rigs},
          {"domain_min", o.domains.min},
          {"domain_max", o.domains.max},
          {"protection", o.protection == Protection::kSign ? "sign" : "encrypt"},
          {"valid_days", o.valid_days}};
}

}  // namespace

std::string SignSmime(const std::string& text, const fs::path& cert_path, const fs::path& key_path) {
  Cert cert = ReadCert(cert_path);
  Key key = ReadKey(key_path);
  const int flags = PKCS7_DETACHED | PKCS7_TEXT | PKCS7_STREAM;
  Bio in(BIO_new_mem_buf(text.data(), static_cast<int>(text.size())));
  Ptr<PKCS7> p7(PKCS7_sign(cert.get(), key.get(), nullptr, in.get(), flags));
  if (!p7) Fail("S/MIME signing with " + cert_path.string());
  Bio out(BIO_new(BIO_s_mem()));
  if (!SMIME_write_PKCS7(out.get(), p7.get(), in.get(), flags)) Fail("writing S/MIME");
  return BioText(out.get());
}

std::vector<std::string> InitPki(const PkiOptions& o) {
  const std::vector<Role> roles = Roles(o.rigs);  // validates the rig ids first
  ParseDomains(std::to_string(o.domains.min) + "-" + std::to_string(o.domains.max));
  if (fs::exists(o.out / "identity_ca.pem")) {
    throw std::runtime_error(o.out.string() + " already holds a PKI (identity_ca.pem); use `rockex security rotate` "
                             "or another --out");
  }
  fs::create_directories(o.out / "ca");
  fs::permissions(o.out / "ca", fs::perms::owner_all, fs::perm_options::replace);
  Key id_key = NewKey(), perm_key = NewKey();
  const int ca_days = std::max(10 * 365, o.valid_days);
  Cert id_ca = MakeCert("rockex identity CA", id_key.get(), nullptr, nullptr, true, 0, ca_days);
  Cert perm_ca = MakeCert("rockex permissions CA", perm_key.get(), nullptr, nullptr, true, 0, ca_days);
  WriteFile(o.out / "ca" / "identity_ca.key", KeyPem(id_key.get()), 0600);
  WriteFile(o.out / "ca" / "permissions_ca.key", KeyPem(perm_key.get()), 0600);
  WriteFile(o.out / "identity_ca.pem", CertPem(id_ca.get()), 0644);
  WriteFile(o.out / "permissions_ca.pem", CertPem(perm_ca.get()), 0644);
  const std::string gov = GovernanceXml(o.domains, o.protection);
  WriteFile(o.out / "governance.xml", gov, 0644);
  WriteFile(o.out / "governance.p7s", SignSmime(gov, o.out / "permissions_ca.pem", o.out / "ca" / "permissions_ca.key"),
            0644);
  WriteFile(o.out / "pki.json", OptionsJson(o).dump(2) + "\n", 0644);
  const Authority a = LoadAuthority(o.out);
  WriteCrl(o.out, a, nlohmann::json::array());
  std::vector<std::string> made;
  for (const auto& r : roles) {
    Issue(o.out, a, r, o.domains, 0, o.valid_days);
    made.push_back(r.identity);
  }
  return made;
}

std::vector<std::string> Reissue(const fs::path& dir, const std::string& which, int valid_days, int valid_from_days) {
  const PkiOptions o = LoadPkiOptions(dir);
  const Authority a = LoadAuthority(dir);
  std::vector<std::string> done;
  for (const auto& r : RolesNamed(o, which)) {
    Issue(dir, a, r, o.domains, valid_from_days, valid_days);
    done.push_back(r.identity);
  }
  return done;
}

std::vector<std::string> Revoke(const fs::path& dir, const std::string& which) {
  const PkiOptions o = LoadPkiOptions(dir);
  const Authority a = LoadAuthority(dir);
  nlohmann::json j = ReadPkiJson(dir);
  nlohmann::json revoked = j.value("revoked", nlohmann::json::array());
  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%S", std::gmtime(&now));
  std::vector<std::string> done;
  for (const auto& r : RolesNamed(o, which)) {
    const IdentityFiles f = FilesOf(dir, r.identity);
    if (!fs::exists(f.certificate)) continue;
    const std::string serial = SerialHex(ReadCert(f.certificate).get());
    bool listed = false;
    for (const auto& e : revoked) listed = listed || e.value("serial", "") == serial;
    if (listed) continue;
    revoked.push_back({{"identity", r.identity},
                       {"serial", serial},
                       {"revoked_at", when},
                       {"revoked_at_s", static_cast<std::int64_t>(now)}});
    done.push_back(r.identity);
  }
  j["revoked"] = revoked;
  WriteFile(dir / "pki.json", j.dump(2) + "\n", 0644);
  WriteCrl(dir, a, revoked);
  return done;
}

#else
namespace {
[[noreturn]] void NoOpenSsl() {
  throw std::runtime_error("this rockex was built without OpenSSL's headers (libssl-dev): run deploy/setup.sh and "
                           "rebuild to make or check a PKI");
}
}  // namespace
std::string SignSmime(const std::string&, const fs::path&, const fs::path&) { NoOpenSsl(); }
std::vector<std::string> InitPki(const PkiOptions&) { NoOpenSsl(); }
std::vector<std::string> Reissue(const fs::path&, const std::string&, int, int) { NoOpenSsl(); }
std::vector<std::string> Revoke(const fs::path&, const std::string&) { NoOpenSsl(); }
#endif

PkiOptions LoadPkiOptions(const fs::path& dir) {
  const nlohmann::json j = ReadPkiJson(dir);
  try {
    PkiOptions o;
    o.out = dir;
    o.rigs = j.at("rigs").get<std::vector<std::string>>();
    o.domains = {j.at("domain_min").get<int>(), j.at("domain_max").get<int>()};
    o.protection = ParseProtection(j.at("protection").get<std::string>());
    o.valid_days = j.value("valid_days", 365);
    return o;
  } catch (const std::exception& e) {
    throw std::runtime_error((dir / "pki.json").string() + " is malformed (" + e.what() + ")");
  }
}

}  // namespace rockex::security
