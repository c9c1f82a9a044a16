# common/security: DDS Security for rockex — who a process is (identity.h),
# what each identity may do (policy.h), the PKI on disk (pki.h) and the
# checks that turn a bad PKI into one line naming the file and the fix
# (check.h). OpenSSL's libcrypto does every cryptographic step; it is loaded
# at run time (libcrypto.h), so only its headers are needed here.
rockex_library(NAME rockex_security SOURCES identity.cc policy.cc pki.cc check.cc libcrypto.cc
  DEPS rockex_util ${CMAKE_DL_LIBS})
