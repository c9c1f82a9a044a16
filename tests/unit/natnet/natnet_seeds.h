// Valid NAT_FRAMEOFDATA datagrams of every supported version, the seeds of
// the robustness and fuzz tests. Test helper, not part of the library.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "natnet/frame_encoder.h"

namespace rockex::natnet::testing {

inline const std::vector<NatNetVersion>& SeedVersions() {
  static const std::vector<NatNetVersion> versions = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {4, 2}, {5, 0}};
  return versions;
}

inline Frame SeedFrame(int n_bodies, bool precision) {
  Frame f;
  f.frame_number = 1000u + static_cast<uint32_t>(n_bodies);
  for (int i = 0; i < n_bodies; ++i) {
    RigidBody b;
    b.id = i + 1;
    b.position_m = {0.1f * static_cast<float>(i), 0.2f, -0.3f};
    b.orientation_xyzw = {0.0f, 0.38268343f, 0.0f, 0.92387953f};
    b.mean_error_m = 0.0005f;
    b.params = (i % 2 == 0) ? kRigidBodyTrackingValid : 0;
    f.rigid_bodies.push_back(b);
  }
  f.timestamp_s = 42.125;
  f.camera_mid_exposure_ticks = 111;
  f.camera_data_received_ticks = 222;
  f.transmit_ticks = 333;
  if (precision) f.precision_timestamp = PrecisionTimestamp{5, 6};
  return f;
}

// (version, datagram) pairs: 0, 1 and 10 bodies, with and without the 4.1+
// precision timestamp.
inline std::vector<std::pair<NatNetVersion, std::vector<uint8_t>>> SeedDatagrams() {
  std::vector<std::pair<NatNetVersion, std::vector<uint8_t>>> seeds;
  for (const NatNetVersion v : SeedVersions()) {
    for (int n : {0, 1, 10}) {
      seeds.emplace_back(v, EncodeFrameOfData(SeedFrame(n, false), v));
      if (v.HasSectionSizes()) seeds.emplace_back(v, EncodeFrameOfData(SeedFrame(n, true), v));
    }
  }
  return seeds;
}

inline void PatchPayloadSize(std::vector<uint8_t>& d) {
  if (d.size() < 4) return;
  const std::size_t payload = d.size() - 4;
  d[2] = static_cast<uint8_t>(payload & 0xFF);
  d[3] = static_cast<uint8_t>((payload >> 8) & 0xFF);
}

}  // namespace rockex::natnet::testing
