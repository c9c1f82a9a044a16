// Parsing and printing of NatNet version strings.
#include "natnet/version.h"

#include <array>
#include <charconv>
#include <stdexcept>

namespace rockex::natnet {

NatNetVersion ParseNatNetVersion(std::string_view text) {
  std::array<uint8_t, 4> parts{0, 0, 0, 0};
  std::size_t n_parts = 0;
  std::size_t pos = 0;
  while (true) {
    const std::size_t dot = text.find('.', pos);
    const std::string_view part = text.substr(pos, dot == std::string_view::npos ? std::string_view::npos : dot - pos);
    unsigned value = 0;
    const auto [end, ec] = std::from_chars(part.data(), part.data() + part.size(), value);
    if (part.empty() || ec != std::errc() || end != part.data() + part.size() || value > 255 || n_parts >= 4) {
      throw std::invalid_argument("NatNet version must be 2-4 dot-separated integers in [0,255], got '" +
                                  std::string(text) + "'");
    }
    parts[n_parts++] = static_cast<uint8_t>(value);
    if (dot == std::string_view::npos) break;
    pos = dot + 1;
  }
  if (n_parts < 2) {
    throw std::invalid_argument("NatNet version needs at least major.minor, got '" + std::string(text) + "'");
  }
  return NatNetVersion{parts[0], parts[1], parts[2], parts[3]};
}

std::string ToString(const NatNetVersion& version) {
  return std::to_string(version.major) + "." + std::to_string(version.minor) + "." +
         std::to_string(version.build) + "." + std::to_string(version.revision);
}

}  // namespace rockex::natnet
