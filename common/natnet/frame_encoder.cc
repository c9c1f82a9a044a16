// NatNet NAT_FRAMEOFDATA encoder (layout in frame_parser.h).
#include "natnet/frame_encoder.h"

#include <stdexcept>
#include <string>

#include "natnet/byte_io.h"
#include "natnet/frame_parser.h"

namespace rockex::natnet {
namespace {

constexpr std::size_t kRigidBodyBytes = 38;

void EmptySection(detail::ByteWriter& out, bool sizes) {
  out.I32(0);
  if (sizes) out.I32(0);
}

}  // namespace

void EncodeFrameOfDataInto(const Frame& frame, NatNetVersion version, std::vector<uint8_t>& bytes) {
  if (!version.IsSupported()) {
    throw std::invalid_argument("EncodeFrameOfData: unsupported NatNet version " + ToString(version));
  }
  if (!frame.other_counts.AllZero()) {
    throw std::invalid_argument("EncodeFrameOfData: only rigid bodies can be encoded; other_counts must be zero");
  }
  const bool sizes = version.HasSectionSizes();
  if (frame.precision_timestamp && !sizes) {
    throw std::invalid_argument("EncodeFrameOfData: precision timestamp needs NatNet >= 4.1, got " +
                                ToString(version));
  }
  if (frame.rigid_bodies.size() > static_cast<std::size_t>(ParseLimits::kMaxRigidBodies)) {
    throw std::invalid_argument("EncodeFrameOfData: " + std::to_string(frame.rigid_bodies.size()) +
                                " rigid bodies, at most " + std::to_string(ParseLimits::kMaxRigidBodies));
  }

  bytes.clear();
  detail::ByteWriter out(bytes);
  out.U16(kMessageFrameOfData);
  out.U16(0);  // payload size, patched below
  out.U32(frame.frame_number);
  EmptySection(out, sizes);  // marker sets
  EmptySection(out, sizes);  // legacy other markers
  out.I32(static_cast<int32_t>(frame.rigid_bodies.size()));
  if (sizes) out.I32(static_cast<int32_t>(frame.rigid_bodies.size() * kRigidBodyBytes));
  for (const RigidBody& body : frame.rigid_bodies) {
    out.I32(body.id);
    for (float v : body.position_m) out.F32(v);
    for (float v : body.orientation_xyzw) out.F32(v);
    out.F32(body.mean_error_m);
    out.U16(body.params);
  }
  EmptySection(out, sizes);             // skeletons
  if (sizes) EmptySection(out, sizes);  // assets (4.1+)
  EmptySection(out, sizes);             // labeled markers
  EmptySection(out, sizes);             // force plates
  EmptySection(out, sizes);             // devices
  out.U32(frame.timecode);
  out.U32(frame.timecode_subframe);
  out.F64(frame.timestamp_s);
  out.U64(frame.camera_mid_exposure_ticks);
  out.U64(frame.camera_data_received_ticks);
  out.U64(frame.transmit_ticks);
  if (frame.precision_timestamp) {
    out.U32(frame.precision_timestamp->seconds);
    out.U32(frame.precision_timestamp->fraction);
  }
  out.U16(frame.params);
  out.U32(0);  // end-of-data tag
  // 1000 bodies take 38 kB, so the payload always fits the uint16 size field.
  out.PatchU16(2, static_cast<uint16_t>(bytes.size() - kHeaderBytes));
}

std::vector<uint8_t> EncodeFrameOfData(const Frame& frame, NatNetVersion version) {
  std::vector<uint8_t> bytes;
  EncodeFrameOfDataInto(frame, version, bytes);
  return bytes;
}

}  // namespace rockex::natnet
