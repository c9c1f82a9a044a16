# Unit tests of common/security: who is which identity, what each may do, and
# a PKI made and checked in a temporary directory (real files, real OpenSSL).
rockex_test(NAME security_policy_test SOURCES policy_test.cc DEPS rockex_security)
rockex_test(NAME security_pki_test SOURCES pki_test.cc DEPS rockex_security)
