// spdlog setup for services and tools: level from flag/env, the service name
// and rig id on every line.
#pragma once

#include <string>

namespace rockex::util {

// Installs the default logger (stderr, colour when a terminal) with the
// pattern "[time] [service rig=<rig>] [level] message". `level` is one of
// trace|debug|info|warn|error|critical|off; an unknown level is "info".
void SetupLogging(const std::string& service, const std::string& rig, const std::string& level);

}  // namespace rockex::util
