// NatNet NAT_FRAMEOFDATA decoder (layout in frame_parser.h).
#include "natnet/frame_parser.h"

#include <stdexcept>

#include "natnet/byte_io.h"

namespace rockex::natnet {
namespace {

constexpr std::size_t kRigidBodyBytes = 4 + 12 + 16 + 4 + 2;       // 38
constexpr std::size_t kLabeledMarkerBytes = 4 + 12 + 4 + 2 + 4;    // 26
constexpr std::size_t kMarkerBytes = 12;

// Walks the payload; the first failure is recorded and every later step is a
// no-op returning false, so the decoding code reads top to bottom.
class Decoder {
 public:
  Decoder(std::span<const uint8_t> payload, NatNetVersion version)
      : in_(payload, kHeaderBytes), sizes_(version.HasSectionSizes()), version_(version) {}

  ParseStatus status;

  bool Fail(ParseError code, const char* field, std::size_t offset, int64_t value = 0) {
    if (status.ok()) status = ParseStatus{code, field, offset, value};
    return false;
  }
  bool I32(int32_t& v, const char* field) {
    const std::size_t at = in_.offset();
    return in_.ReadI32(v) || Fail(ParseError::kOutOfData, field, at);
  }
  bool U32(uint32_t& v, const char* field) {
    const std::size_t at = in_.offset();
    return in_.ReadU32(v) || Fail(ParseError::kOutOfData, field, at);
  }
  bool U16(uint16_t& v, const char* field) {
    const std::size_t at = in_.offset();
    return in_.ReadU16(v) || Fail(ParseError::kOutOfData, field, at);
  }
  bool U64(uint64_t& v, const char* field) {
    const std::size_t at = in_.offset();
    return in_.ReadU64(v) || Fail(ParseError::kOutOfData, field, at);
  }
  bool F32(float& v, const char* field) {
    const std::size_t at = in_.offset();
    return in_.ReadF32(v) || Fail(ParseError::kOutOfData, field, at);
  }
  bool F64(double& v, const char* field) {
    const std::size_t at = in_.offset();
    return in_.ReadF64(v) || Fail(ParseError::kOutOfData, field, at);
  }
  bool Skip(std::size_t n, const char* field) {
    const std::size_t at = in_.offset();
    return in_.Skip(n) || Fail(ParseError::kOutOfData, field, at);
  }

  // A count in [0, limit] whose items (each at least min_item_bytes) could
  // fit in what is left of the payload.
  bool Count(int32_t& n, int32_t limit, std::size_t min_item_bytes, const char* field) {
    const std::size_t at = in_.offset();
    if (!I32(n, field)) return false;
    if (n < 0 || n > limit) return Fail(ParseError::kCountOutOfRange, field, at, n);
    if (static_cast<std::size_t>(n) * min_item_bytes > in_.remaining()) {
      return Fail(ParseError::kOutOfData, field, at, n);
    }
    return true;
  }

  // Section = count, [byte size], items. `items` decodes the n items.
  template <typename Items>
  bool Section(int32_t& n, int32_t limit, std::size_t min_item_bytes, const char* field, Items&& items) {
    const std::size_t count_at = in_.offset();
    if (!I32(n, field)) return false;
    if (n < 0 || n > limit) return Fail(ParseError::kCountOutOfRange, field, count_at, n);
    int32_t declared_bytes = 0;
    const std::size_t size_at = in_.offset();
    if (sizes_ && !I32(declared_bytes, field)) return false;
    if (static_cast<std::size_t>(n) * min_item_bytes > in_.remaining()) {
      return Fail(ParseError::kOutOfData, field, count_at, n);
    }
    const std::size_t items_at = in_.offset();
    if (!items(n)) return false;
    if (sizes_ && (declared_bytes < 0 || static_cast<std::size_t>(declared_bytes) != in_.offset() - items_at)) {
      return Fail(ParseError::kSectionSizeMismatch, field, size_at, declared_bytes);
    }
    return true;
  }

  bool RigidBodyItem(RigidBody* out, const char* field) {
    RigidBody body;
    const bool ok = I32(body.id, field) && F32(body.position_m[0], field) && F32(body.position_m[1], field) &&
                    F32(body.position_m[2], field) && F32(body.orientation_xyzw[0], field) &&
                    F32(body.orientation_xyzw[1], field) && F32(body.orientation_xyzw[2], field) &&
                    F32(body.orientation_xyzw[3], field) && F32(body.mean_error_m, field) &&
                    U16(body.params, field);
    if (ok && out != nullptr) *out = body;
    return ok;
  }

  bool ChannelBlocks(int32_t n, const char* field) {
    for (int32_t i = 0; i < n; ++i) {
      int32_t id = 0;
      int32_t channels = 0;
      if (!I32(id, field) || !Count(channels, ParseLimits::kMaxChannels, 4, field)) return false;
      for (int32_t c = 0; c < channels; ++c) {
        int32_t frames = 0;
        if (!Count(frames, ParseLimits::kMaxFramesPerChannel, 4, field) ||
            !Skip(static_cast<std::size_t>(frames) * 4, field)) {
          return false;
        }
      }
    }
    return true;
  }

  bool Decode(Frame& frame) {
    frame.rigid_bodies.clear();
    frame.other_counts = OtherSectionCounts{};
    frame.precision_timestamp.reset();
    OtherSectionCounts& counts = frame.other_counts;

    if (!U32(frame.frame_number, "frame number")) return false;

    if (!Section(counts.marker_sets, ParseLimits::kMaxMarkerSets, 1 + 4, "marker sets", [&](int32_t n) {
          for (int32_t i = 0; i < n; ++i) {
            std::string_view name;
            const std::size_t at = in_.offset();
            if (!in_.ReadCString(ParseLimits::kMaxNameBytes, name)) {
              return Fail(ParseError::kBadString, "marker set name", at);
            }
            int32_t markers = 0;
            if (!Count(markers, ParseLimits::kMaxMarkersPerSet, kMarkerBytes, "marker set markers") ||
                !Skip(static_cast<std::size_t>(markers) * kMarkerBytes, "marker set markers")) {
              return false;
            }
          }
          return true;
        })) {
      return false;
    }

    if (!Section(counts.legacy_markers, ParseLimits::kMaxLegacyMarkers, kMarkerBytes, "legacy markers",
                 [&](int32_t n) { return Skip(static_cast<std::size_t>(n) * kMarkerBytes, "legacy markers"); })) {
      return false;
    }

    int32_t n_bodies = 0;
    if (!Section(n_bodies, ParseLimits::kMaxRigidBodies, kRigidBodyBytes, "rigid bodies", [&](int32_t n) {
          frame.rigid_bodies.resize(static_cast<std::size_t>(n));
          for (RigidBody& body : frame.rigid_bodies) {
            if (!RigidBodyItem(&body, "rigid body")) return false;
          }
          return true;
        })) {
      return false;
    }

    if (!Section(counts.skeletons, ParseLimits::kMaxSkeletons, 8, "skeletons", [&](int32_t n) {
          for (int32_t i = 0; i < n; ++i) {
            int32_t id = 0;
            int32_t bones = 0;
            if (!I32(id, "skeleton id") ||
                !Count(bones, ParseLimits::kMaxBonesPerSkeleton, kRigidBodyBytes, "skeleton bones") ||
                !Skip(static_cast<std::size_t>(bones) * kRigidBodyBytes, "skeleton bones")) {
              return false;
            }
          }
          return true;
        })) {
      return false;
    }

    if (version_.HasSectionSizes() &&
        !Section(counts.assets, ParseLimits::kMaxAssets, 12, "assets", [&](int32_t n) {
          for (int32_t i = 0; i < n; ++i) {
            int32_t id = 0;
            int32_t bodies = 0;
            int32_t markers = 0;
            if (!I32(id, "asset id") ||
                !Count(bodies, ParseLimits::kMaxAssetRigidBodies, kRigidBodyBytes, "asset rigid bodies") ||
                !Skip(static_cast<std::size_t>(bodies) * kRigidBodyBytes, "asset rigid bodies") ||
                !Count(markers, ParseLimits::kMaxAssetMarkers, kLabeledMarkerBytes, "asset markers") ||
                !Skip(static_cast<std::size_t>(markers) * kLabeledMarkerBytes, "asset markers")) {
              return false;
            }
          }
          return true;
        })) {
      return false;
    }

    if (!Section(counts.labeled_markers, ParseLimits::kMaxLabeledMarkers, kLabeledMarkerBytes, "labeled markers",
                 [&](int32_t n) {
                   return Skip(static_cast<std::size_t>(n) * kLabeledMarkerBytes, "labeled markers");
                 })) {
      return false;
    }

    if (!Section(counts.force_plates, ParseLimits::kMaxForcePlates, 8, "force plates",
                 [&](int32_t n) { return ChannelBlocks(n, "force plates"); })) {
      return false;
    }
    if (!Section(counts.devices, ParseLimits::kMaxDevices, 8, "devices",
                 [&](int32_t n) { return ChannelBlocks(n, "devices"); })) {
      return false;
    }

    if (!U32(frame.timecode, "timecode") || !U32(frame.timecode_subframe, "timecode subframe") ||
        !F64(frame.timestamp_s, "timestamp") || !U64(frame.camera_mid_exposure_ticks, "mid-exposure timestamp") ||
        !U64(frame.camera_data_received_ticks, "data received timestamp") ||
        !U64(frame.transmit_ticks, "transmit timestamp")) {
      return false;
    }
    // What is left must be exactly [precision timestamp (4.1+)] params + eod.
    constexpr std::size_t kTail = 2 + 4;
    constexpr std::size_t kPrecision = 4 + 4;
    if (version_.HasSectionSizes() && in_.remaining() == kTail + kPrecision) {
      PrecisionTimestamp precision;
      U32(precision.seconds, "precision timestamp");
      U32(precision.fraction, "precision timestamp");
      frame.precision_timestamp = precision;
    }
    uint32_t end_of_data = 0;
    if (!U16(frame.params, "frame params") || !U32(end_of_data, "end-of-data tag")) return false;
    if (in_.remaining() != 0) {
      return Fail(ParseError::kUnusedPayload, "end-of-data tag", in_.offset(),
                  static_cast<int64_t>(in_.remaining()));
    }
    if (end_of_data != 0) return Fail(ParseError::kBadEndTag, "end-of-data tag", in_.offset() - 4, end_of_data);
    return true;
  }

 private:
  detail::ByteReader in_;
  bool sizes_;
  NatNetVersion version_;
};

}  // namespace

const char* ToString(ParseError error) {
  switch (error) {
    case ParseError::kOk: return "ok";
    case ParseError::kUnsupportedVersion: return "unsupported_version";
    case ParseError::kTooShort: return "too_short";
    case ParseError::kOversized: return "oversized";
    case ParseError::kNotFrameOfData: return "not_frame_of_data";
    case ParseError::kTruncated: return "truncated";
    case ParseError::kTrailingBytes: return "trailing_bytes";
    case ParseError::kOutOfData: return "out_of_data";
    case ParseError::kCountOutOfRange: return "count_out_of_range";
    case ParseError::kSectionSizeMismatch: return "section_size_mismatch";
    case ParseError::kBadString: return "bad_string";
    case ParseError::kUnusedPayload: return "unused_payload";
    case ParseError::kBadEndTag: return "bad_end_tag";
  }
  return "unknown";
}

std::string ParseStatus::Describe() const {
  if (ok()) return "ok";
  std::string text = ToString(code);
  text += " in '";
  text += field;
  text += "' at byte " + std::to_string(offset);
  switch (code) {
    case ParseError::kNotFrameOfData: text += " (message id " + std::to_string(value) + ")"; break;
    case ParseError::kTruncated:
    case ParseError::kTrailingBytes: text += " (header payload size " + std::to_string(value) + ")"; break;
    case ParseError::kOversized:
    case ParseError::kTooShort: text += " (datagram bytes " + std::to_string(value) + ")"; break;
    case ParseError::kCountOutOfRange:
    case ParseError::kOutOfData:
      if (value != 0) text += " (count " + std::to_string(value) + ")";
      break;
    case ParseError::kSectionSizeMismatch: text += " (declared size " + std::to_string(value) + ")"; break;
    case ParseError::kUnusedPayload: text += " (" + std::to_string(value) + " bytes left)"; break;
    case ParseError::kBadEndTag: text += " (tag " + std::to_string(value) + ")"; break;
    default: break;
  }
  return text;
}

ParseStatus ParseFrameOfDataInto(std::span<const uint8_t> datagram, NatNetVersion version, Frame& frame) {
  const auto n = static_cast<int64_t>(datagram.size());
  if (!version.IsSupported()) {
    return ParseStatus{ParseError::kUnsupportedVersion, "version", 0, version.major * 256 + version.minor};
  }
  if (datagram.size() > kMaxDatagramBytes) return ParseStatus{ParseError::kOversized, "datagram", 0, n};
  if (datagram.size() < kHeaderBytes) return ParseStatus{ParseError::kTooShort, "header", 0, n};
  detail::ByteReader header(datagram);
  uint16_t message_id = 0;
  uint16_t payload_bytes = 0;
  header.ReadU16(message_id);
  header.ReadU16(payload_bytes);
  if (message_id != kMessageFrameOfData) {
    return ParseStatus{ParseError::kNotFrameOfData, "header", 0, message_id};
  }
  const std::size_t actual_payload = datagram.size() - kHeaderBytes;
  if (actual_payload < payload_bytes) return ParseStatus{ParseError::kTruncated, "header", 2, payload_bytes};
  if (actual_payload > payload_bytes) return ParseStatus{ParseError::kTrailingBytes, "header", 2, payload_bytes};

  Decoder decoder(datagram.subspan(kHeaderBytes), version);
  decoder.Decode(frame);
  return decoder.status;
}

const Frame& ParseResult::value() const {
  if (!frame_) throw std::logic_error("ParseResult::value() on an error: " + status_.Describe());
  return *frame_;
}

ParseResult ParseFrameOfData(std::span<const uint8_t> datagram, NatNetVersion version) {
  Frame frame;
  const ParseStatus status = ParseFrameOfDataInto(datagram, version, frame);
  if (!status.ok()) return ParseResult(status);
  return ParseResult(std::move(frame));
}

}  // namespace rockex::natnet
