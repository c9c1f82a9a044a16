#include "dds/participant.h"

#include <dds/ddsrt/log.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>

#include "dds/error.h"

namespace rockex::dds {
namespace {

// Cyclone reports configuration problems through its log; keep the first
// error line so the exception (and the service's one-line error) says why.
struct LogCapture {
  std::mutex mutex;
  std::string first_error;
};
LogCapture& Capture() {
  static LogCapture capture;
  return capture;
}
void CaptureSink(void*, const dds_log_data_t* data) {
  auto& c = Capture();
  std::lock_guard lock(c.mutex);
  if (c.first_error.empty() && data->message != nullptr) {
    std::string line(data->message, data->size);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    c.first_error = line;
  }
}

std::string NormaliseConfig(const std::string& config) {
  if (config.empty() || config.front() == '<' || config.rfind("file:", 0) == 0) return config;
  if (std::filesystem::exists(config)) return "file://" + std::filesystem::absolute(config).string();
  throw ConfigError("Cyclone DDS config '" + config + "' is neither XML, a file URI nor an existing file",
                    DDS_RETCODE_BAD_PARAMETER);
}

// A domain can be created once per process; later participants reuse it.
std::mutex domains_mutex;
std::map<int, dds_entity_t> domains;

}  // namespace

Participant::Participant(int domain_id, const std::string& config) : domain_id_(domain_id) {
  const bool env_config = std::getenv("CYCLONEDDS_URI") != nullptr;
  {
    std::lock_guard lock(Capture().mutex);
    Capture().first_error.clear();
  }
  dds_set_log_sink(CaptureSink, nullptr);
  auto restore = [] { dds_set_log_sink(nullptr, nullptr); };
  auto reason = [](const char* fallback) {
    std::lock_guard lock(Capture().mutex);
    return Capture().first_error.empty() ? std::string(fallback) : Capture().first_error;
  };
  if (!config.empty()) {
    const std::string normalised = NormaliseConfig(config);
    std::lock_guard lock(domains_mutex);
    if (domains.find(domain_id) == domains.end()) {
      const dds_entity_t d = dds_create_domain(static_cast<dds_domainid_t>(domain_id), normalised.c_str());
      if (d < 0) {
        restore();
        throw ConfigError("invalid Cyclone DDS config (" + reason("rejected") + ")", d);
      }
      domains[domain_id] = d;
    }
  }
  const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(domain_id), nullptr, nullptr);
  restore();
  if (p < 0) {
    if (env_config && config.empty()) {
      throw ConfigError("invalid Cyclone DDS config from CYCLONEDDS_URI (" + reason("rejected") + ")", p);
    }
    throw DdsError("creating participant on domain " + std::to_string(domain_id) + " (" +
                       reason("no detail") + ")",
                   p);
  }
  participant_ = Entity(p);
}

}  // namespace rockex::dds
