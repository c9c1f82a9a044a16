// The start-up handshake of every rockex service with whoever started it
// (RigStack, scripts, tests): one stdout line "ready <who>" once the
// service's inputs and outputs are matched and it can do its job, so a
// campaign's first trial never races a service that is still starting.
#pragma once

#include <cstdio>
#include <string>

namespace rockex::util {

inline void AnnounceReady(const std::string& who) {
  std::printf("ready %s\n", who.c_str());
  std::fflush(stdout);
}

}  // namespace rockex::util
