#include <dlfcn.h>

#include <stdexcept>
#include <string>

#define ROCKEX_LIBCRYPTO_NO_REDIRECT
#include "security/libcrypto.h"

#if ROCKEX_HAVE_LIBCRYPTO
namespace rockex::security {
namespace {
struct Loaded {
  LibCrypto table;
  std::string error;
};

const Loaded& Load() {
  static const Loaded loaded = [] {
    Loaded l;
    void* h = ::dlopen("libcrypto.so.3", RTLD_NOW | RTLD_LOCAL);
    if (h == nullptr) {
      l.error = std::string("cannot load OpenSSL's libcrypto.so.3 (") + ::dlerror() + "; Debian package libssl3)";
      return l;
    }
#define ROCKEX_LIBCRYPTO_RESOLVE(f)                                                              \
  l.table.f = reinterpret_cast<decltype(l.table.f)>(::dlsym(h, #f));                             \
  if (l.table.f == nullptr && l.error.empty()) l.error = "libcrypto.so.3 has no " #f;
    ROCKEX_LIBCRYPTO_FUNCTIONS(ROCKEX_LIBCRYPTO_RESOLVE)
#undef ROCKEX_LIBCRYPTO_RESOLVE
    return l;
  }();
  return loaded;
}
}  // namespace

const LibCrypto& Crypto() {
  const Loaded& l = Load();
  if (!l.error.empty()) throw std::runtime_error(l.error);
  return l.table;
}

bool HaveCrypto() { return Load().error.empty(); }

}  // namespace rockex::security
#endif
