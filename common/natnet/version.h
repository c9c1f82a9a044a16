// The NatNet bitstream version a client decodes with. NatNet clients learn it
// from the server's NAT_SERVERINFO reply; here it is configuration.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace rockex::natnet {

// major.minor[.build.revision]. Only (major, minor) changes the frame layout.
struct NatNetVersion {
  uint8_t major = 4;
  uint8_t minor = 1;
  uint8_t build = 0;
  uint8_t revision = 0;

  // True when (major, minor) >= (other_major, other_minor), compared as a
  // pair, so 5.0 is at least 4.1.
  constexpr bool AtLeast(int other_major, int other_minor) const {
    return major > other_major || (major == other_major && minor >= other_minor);
  }
  // 4.1 and later carry an int32 byte size after every section count and an
  // assets section after the skeletons.
  constexpr bool HasSectionSizes() const { return AtLeast(4, 1); }
  // Versions this library decodes and encodes: 3.0 <= version < 6.0. 2.x has a
  // different rigid-body layout and 6+ is unknown, so both are refused.
  constexpr bool IsSupported() const { return AtLeast(3, 0) && !AtLeast(6, 0); }

  friend constexpr bool operator==(const NatNetVersion&, const NatNetVersion&) = default;
};

// "3.1", "4.1.0.0", "5.0": 2 to 4 dot-separated integers in [0, 255].
// Throws std::invalid_argument on anything else (it does not check support).
NatNetVersion ParseNatNetVersion(std::string_view text);
std::string ToString(const NatNetVersion& version);

}  // namespace rockex::natnet
