// OpenSSL's libcrypto, loaded at run time (dlopen "libcrypto.so.3") rather
// than linked: the library is always there where DDS Security can run
// (Cyclone's security plugins link it; libddsc0debian depends on libssl3),
// while the binaries' own dependencies stay those of the image's runtime
// stage. Compiled only with the headers (libssl-dev, deploy/setup.sh);
// without them ROCKEX_HAVE_LIBCRYPTO is 0 and security/pki.h and check.h
// say so instead of working.
//
// Include it after nothing else of OpenSSL: the functions used below are
// redirected (#define) to the loaded table, so the code reads as plain
// OpenSSL.
#pragma once

#if __has_include(<openssl/x509.h>)
#define ROCKEX_HAVE_LIBCRYPTO 1
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>

#define ROCKEX_LIBCRYPTO_FUNCTIONS(X)                                                                           \
  X(ASN1_TIME_to_tm) X(BIO_ctrl) X(BIO_free_all) X(BIO_new) X(BIO_new_file) X(BIO_new_mem_buf) X(BIO_s_mem)     \
  X(BN_free) X(BN_new) X(BN_rand) X(BN_to_ASN1_INTEGER) X(ERR_clear_error) X(ERR_error_string_n)                 \
  X(ERR_get_error) X(EVP_PKEY_Q_keygen) X(EVP_PKEY_free) X(EVP_sha256) X(PEM_read_bio_PrivateKey)               \
  X(PEM_read_bio_X509) X(PEM_write_bio_PrivateKey) X(PEM_write_bio_X509) X(PKCS7_free) X(PKCS7_sign)           \
  X(PKCS7_verify) X(SMIME_read_PKCS7) X(SMIME_write_PKCS7) X(X509V3_EXT_conf_nid) X(X509V3_set_ctx)             \
  X(X509_EXTENSION_free) X(X509_NAME_add_entry_by_txt) X(X509_NAME_print_ex) X(X509_STORE_CTX_free)            \
  X(X509_STORE_CTX_get_error) X(X509_STORE_CTX_init) X(X509_STORE_CTX_new) X(X509_STORE_add_cert)              \
  X(X509_STORE_free) X(X509_STORE_new) X(X509_add_ext) X(X509_check_private_key) X(X509_cmp_current_time)      \
  X(X509_free) X(X509_get0_notAfter) X(X509_get0_notBefore) X(X509_get_serialNumber) X(X509_get_subject_name)  \
  X(X509_getm_notAfter) X(X509_getm_notBefore) X(X509_gmtime_adj) X(X509_new) X(X509_set_issuer_name)          \
  X(X509_set_pubkey) X(X509_set_version) X(X509_sign) X(X509_verify_cert) X(X509_verify_cert_error_string)     \
  X(ASN1_INTEGER_to_BN) X(ASN1_STRING_free) X(BN_bn2hex) X(BN_hex2bn) X(CRYPTO_free)                         \
  X(PEM_read_bio_X509_CRL) X(PEM_write_bio_X509_CRL) X(X509_CRL_add0_revoked) X(X509_CRL_free)                   \
  X(X509_CRL_get0_by_serial) X(X509_CRL_new) X(X509_CRL_set1_lastUpdate) X(X509_CRL_set1_nextUpdate)             \
  X(X509_CRL_set_issuer_name) X(X509_CRL_set_version) X(X509_CRL_sign) X(X509_CRL_sort) X(X509_CRL_verify)       \
  X(X509_REVOKED_free) X(X509_REVOKED_get0_revocationDate) X(X509_REVOKED_new)                                   \
  X(X509_REVOKED_set_revocationDate) X(X509_REVOKED_set_serialNumber) X(X509_get0_pubkey)

namespace rockex::security {

struct LibCrypto {
#define ROCKEX_LIBCRYPTO_MEMBER(f) decltype(&::f) f = nullptr;
  ROCKEX_LIBCRYPTO_FUNCTIONS(ROCKEX_LIBCRYPTO_MEMBER)
#undef ROCKEX_LIBCRYPTO_MEMBER
};

// The loaded library; throws std::runtime_error when it cannot be loaded.
const LibCrypto& Crypto();
// Whether it can be loaded (never throws).
bool HaveCrypto();

}  // namespace rockex::security

#ifndef ROCKEX_LIBCRYPTO_NO_REDIRECT
#define ASN1_TIME_to_tm (::rockex::security::Crypto().ASN1_TIME_to_tm)
#define BIO_ctrl (::rockex::security::Crypto().BIO_ctrl)
#define BIO_free_all (::rockex::security::Crypto().BIO_free_all)
#define BIO_new (::rockex::security::Crypto().BIO_new)
#define BIO_new_file (::rockex::security::Crypto().BIO_new_file)
#define BIO_new_mem_buf (::rockex::security::Crypto().BIO_new_mem_buf)
#define BIO_s_mem (::rockex::security::Crypto().BIO_s_mem)
#define BN_free (::rockex::security::Crypto().BN_free)
#define BN_new (::rockex::security::Crypto().BN_new)
#define BN_rand (::rockex::security::Crypto().BN_rand)
#define BN_to_ASN1_INTEGER (::rockex::security::Crypto().BN_to_ASN1_INTEGER)
#define ERR_clear_error (::rockex::security::Crypto().ERR_clear_error)
#define ERR_error_string_n (::rockex::security::Crypto().ERR_error_string_n)
#define ERR_get_error (::rockex::security::Crypto().ERR_get_error)
#define EVP_PKEY_Q_keygen (::rockex::security::Crypto().EVP_PKEY_Q_keygen)
#define EVP_PKEY_free (::rockex::security::Crypto().EVP_PKEY_free)
#define EVP_sha256 (::rockex::security::Crypto().EVP_sha256)
#define PEM_read_bio_PrivateKey (::rockex::security::Crypto().PEM_read_bio_PrivateKey)
#define PEM_read_bio_X509 (::rockex::security::Crypto().PEM_read_bio_X509)
#define PEM_write_bio_PrivateKey (::rockex::security::Crypto().PEM_write_bio_PrivateKey)
#define PEM_write_bio_X509 (::rockex::security::Crypto().PEM_write_bio_X509)
#define PKCS7_free (::rockex::security::Crypto().PKCS7_free)
#define PKCS7_sign (::rockex::security::Crypto().PKCS7_sign)
#define PKCS7_verify (::rockex::security::Crypto().PKCS7_verify)
#define SMIME_read_PKCS7 (::rockex::security::Crypto().SMIME_read_PKCS7)
#define SMIME_write_PKCS7 (::rockex::security::Crypto().SMIME_write_PKCS7)
#define X509V3_EXT_conf_nid (::rockex::security::Crypto().X509V3_EXT_conf_nid)
#define X509V3_set_ctx (::rockex::security::Crypto().X509V3_set_ctx)
#define X509_EXTENSION_free (::rockex::security::Crypto().X509_EXTENSION_free)
#define X509_NAME_add_entry_by_txt (::rockex::security::Crypto().X509_NAME_add_entry_by_txt)
#define X509_NAME_print_ex (::rockex::security::Crypto().X509_NAME_print_ex)
#define X509_STORE_CTX_free (::rockex::security::Crypto().X509_STORE_CTX_free)
#define X509_STORE_CTX_get_error (::rockex::security::Crypto().X509_STORE_CTX_get_error)
#define X509_STORE_CTX_init (::rockex::security::Crypto().X509_STORE_CTX_init)
#define X509_STORE_CTX_new (::rockex::security::Crypto().X509_STORE_CTX_new)
#define X509_STORE_add_cert (::rockex::security::Crypto().X509_STORE_add_cert)
#define X509_STORE_free (::rockex::security::Crypto().X509_STORE_free)
#define X509_STORE_new (::rockex::security::Crypto().X509_STORE_new)
#define X509_add_ext (::rockex::security::Crypto().X509_add_ext)
#define X509_check_private_key (::rockex::security::Crypto().X509_check_private_key)
#define X509_cmp_current_time (::rockex::security::Crypto().X509_cmp_current_time)
#define X509_free (::rockex::security::Crypto().X509_free)
#define X509_get0_notAfter (::rockex::security::Crypto().X509_get0_notAfter)
#define X509_get0_notBefore (::rockex::security::Crypto().X509_get0_notBefore)
#define X509_get_serialNumber (::rockex::security::Crypto().X509_get_serialNumber)
#define X509_get_subject_name (::rockex::security::Crypto().X509_get_subject_name)
#define X509_getm_notAfter (::rockex::security::Crypto().X509_getm_notAfter)
#define X509_getm_notBefore (::rockex::security::Crypto().X509_getm_notBefore)
#define X509_gmtime_adj (::rockex::security::Crypto().X509_gmtime_adj)
#define X509_new (::rockex::security::Crypto().X509_new)
#define X509_set_issuer_name (::rockex::security::Crypto().X509_set_issuer_name)
#define X509_set_pubkey (::rockex::security::Crypto().X509_set_pubkey)
#define X509_set_version (::rockex::security::Crypto().X509_set_version)
#define X509_sign (::rockex::security::Crypto().X509_sign)
#define X509_verify_cert (::rockex::security::Crypto().X509_verify_cert)
#define X509_verify_cert_error_string (::rockex::security::Crypto().X509_verify_cert_error_string)
#define ASN1_INTEGER_to_BN (::rockex::security::Crypto().ASN1_INTEGER_to_BN)
#define ASN1_STRING_free (::rockex::security::Crypto().ASN1_STRING_free)
#define BN_bn2hex (::rockex::security::Crypto().BN_bn2hex)
#define BN_hex2bn (::rockex::security::Crypto().BN_hex2bn)
#define CRYPTO_free (::rockex::security::Crypto().CRYPTO_free)
#define PEM_read_bio_X509_CRL (::rockex::security::Crypto().PEM_read_bio_X509_CRL)
#define PEM_write_bio_X509_CRL (::rockex::security::Crypto().PEM_write_bio_X509_CRL)
#define X509_CRL_add0_revoked (::rockex::security::Crypto().X509_CRL_add0_revoked)
#define X509_CRL_free (::rockex::security::Crypto().X509_CRL_free)
#define X509_CRL_get0_by_serial (::rockex::security::Crypto().X509_CRL_get0_by_serial)
#define X509_CRL_new (::rockex::security::Crypto().X509_CRL_new)
#define X509_CRL_set1_lastUpdate (::rockex::security::Crypto().X509_CRL_set1_lastUpdate)
#define X509_CRL_set1_nextUpdate (::rockex::security::Crypto().X509_CRL_set1_nextUpdate)
#define X509_CRL_set_issuer_name (::rockex::security::Crypto().X509_CRL_set_issuer_name)
#define X509_CRL_set_version (::rockex::security::Crypto().X509_CRL_set_version)
#define X509_CRL_sign (::rockex::security::Crypto().X509_CRL_sign)
#define X509_CRL_sort (::rockex::security::Crypto().X509_CRL_sort)
#define X509_CRL_verify (::rockex::security::Crypto().X509_CRL_verify)
#define X509_REVOKED_free (::rockex::security::Crypto().X509_REVOKED_free)
#define X509_REVOKED_get0_revocationDate (::rockex::security::Crypto().X509_REVOKED_get0_revocationDate)
#define X509_REVOKED_new (::rockex::security::Crypto().X509_REVOKED_new)
#define X509_REVOKED_set_revocationDate (::rockex::security::Crypto().X509_REVOKED_set_revocationDate)
#define X509_REVOKED_set_serialNumber (::rockex::security::Crypto().X509_REVOKED_set_serialNumber)
#define X509_get0_pubkey (::rockex::security::Crypto().X509_get0_pubkey)

#include <memory>

namespace rockex::security {
// Owning pointers of OpenSSL objects, freed through the loaded table.
template <class T>
struct Free;
#define ROCKEX_LIBCRYPTO_FREE(T, fn)       \
  template <>                              \
  struct Free<T> {                         \
    void operator()(T* p) const { fn(p); } \
  };
ROCKEX_LIBCRYPTO_FREE(X509, X509_free)
ROCKEX_LIBCRYPTO_FREE(EVP_PKEY, EVP_PKEY_free)
ROCKEX_LIBCRYPTO_FREE(BIO, BIO_free_all)
ROCKEX_LIBCRYPTO_FREE(BIGNUM, BN_free)
ROCKEX_LIBCRYPTO_FREE(PKCS7, PKCS7_free)
ROCKEX_LIBCRYPTO_FREE(X509_STORE, X509_STORE_free)
ROCKEX_LIBCRYPTO_FREE(X509_STORE_CTX, X509_STORE_CTX_free)
ROCKEX_LIBCRYPTO_FREE(X509_CRL, X509_CRL_free)
ROCKEX_LIBCRYPTO_FREE(X509_REVOKED, X509_REVOKED_free)
ROCKEX_LIBCRYPTO_FREE(ASN1_STRING, ASN1_STRING_free)  // ASN1_INTEGER, ASN1_TIME
#undef ROCKEX_LIBCRYPTO_FREE
template <class T>
using Ptr = std::unique_ptr<T, Free<T>>;
}  // namespace rockex::security
#endif  // ROCKEX_LIBCRYPTO_NO_REDIRECT
#else
#define ROCKEX_HAVE_LIBCRYPTO 0
#endif
