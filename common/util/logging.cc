#include "util/logging.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

namespace rockex::util {

void SetupLogging(const std::string& service, const std::string& rig, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(service);
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [" + service + " rig=" + rig + "] [%^%l%$] %v");
  logger->set_level(spdlog::level::from_str(level));
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

}  // namespace rockex::util
