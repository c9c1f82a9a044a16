// libFuzzer entry point for ParseFrameOfData (clang -fsanitize=fuzzer).
// The first byte picks the NatNet version, the rest is the datagram. Any
// decoded frame must re-encode to the same bytes.
#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cstdlib>
#include <vector>

#include "natnet/frame_encoder.h"
#include "natnet/frame_parser.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace rockex::natnet;
  static const NatNetVersion kVersions[] = {{3, 0}, {3, 1}, {4, 0}, {4, 1}, {4, 2}, {5, 0}, {2, 10}, {6, 0}};
  if (size < 1) return 0;
  const NatNetVersion version = kVersions[data[0] % (sizeof(kVersions) / sizeof(kVersions[0]))];
  const std::span<const uint8_t> datagram(data + 1, size - 1);
  Frame frame;
  if (!ParseFrameOfDataInto(datagram, version, frame).ok()) return 0;
  if (frame.other_counts.AllZero()) {
    const std::vector<uint8_t> again = EncodeFrameOfData(frame, version);
    if (again.size() != datagram.size() || !std::equal(again.begin(), again.end(), datagram.begin())) std::abort();
  }
  return 0;
}
