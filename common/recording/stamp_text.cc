// recording::SecondsText (see stamp_text.h).
#include "recording/stamp_text.h"

#include <cinttypes>
#include <cstdio>

namespace rockex::recording {

std::string SecondsText(uint64_t ns) {
  constexpr uint64_t kNsPerS = 1'000'000'000;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%" PRIu64 ".%09" PRIu64, ns / kNsPerS, ns % kNsPerS);
  return buf;
}

}  // namespace rockex::recording
