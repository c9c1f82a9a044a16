# common/security: DDS Security for rockex — who a process is (identity.h),
# what each identity may do (policy.h), the PKI on disk (pki.h) and the
# checks that turn a bad PKI into one line naming the file and the fix
# (check.h). OpenSSL (libcrypto) does every cryptographic step.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
rockex_library(NAME rockex_security SOURCES identity.cc policy.cc pki.cc check.cc
  DEPS rockex_util OpenSSL::Crypto)
