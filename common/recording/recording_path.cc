// Recording file names.
#include "recording/recording_path.h"

#include <cstdio>
#include <ctime>
#include <stdexcept>

namespace rockex::recording {

std::string RecordingFileName(std::string_view dir, std::string_view rig_id,
                              std::chrono::system_clock::time_point start, uint32_t episode, uint32_t part) {
  if (rig_id.empty()) throw std::invalid_argument("RecordingFileName: empty rig id");
  for (char ch : rig_id) {
    bool ok = (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') || ch == '_' ||
              ch == '-' || ch == '.';
    if (!ok) throw std::invalid_argument("RecordingFileName: rig id '" + std::string(rig_id) + "' is not filename-safe");
  }
  const std::time_t t = std::chrono::system_clock::to_time_t(start);
  std::tm utc{};
  gmtime_r(&t, &utc);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &utc);
  char ep[32];
  std::snprintf(ep, sizeof ep, "_ep%04u", episode);
  std::string name;
  if (!dir.empty()) {
    name.append(dir);
    if (name.back() != '/') name.push_back('/');
  }
  name.append(rig_id).append("_").append(stamp).append(ep);
  if (part > 0) {
    char p[32];
    std::snprintf(p, sizeof p, "_p%02u", part);
    name.append(p);
  }
  name.append(".mcap");
  return name;
}

}  // namespace rockex::recording
