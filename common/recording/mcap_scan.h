// A forgiving front-to-back scan of an MCAP data section: visits every
// Schema, Channel and Message record that is complete, including those of a
// chunk that was still being written (mcap_writer.h) or was cut short, and
// stops at Data End or the first record that is incomplete or malformed.
// Shared by the linear McapReader path and Recover().
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "recording/mcap_encoding.h"
#include "recording/mcap_types.h"

namespace rockex::recording {

struct ScanVisitor {
  std::function<void(const Schema&)> on_schema;
  std::function<void(const Channel&)> on_channel;
  std::function<void(const MessageView&)> on_message;  // file_offset/record_size filled in
};

struct ScanResult {
  HeaderRecord header;
  bool reached_data_end = false;   // a Data End record ended the scan
  uint64_t end_offset = 0;         // one past the last byte the scan used
  uint64_t chunks_complete = 0;    // chunks whose record was whole
  uint64_t chunks_salvaged = 0;    // open or cut chunks whose complete records were used
  std::vector<std::string> warnings;  // CRC mismatches, malformed records, unsupported compression
};

// Throws McapError when the bytes are not (a prefix of) an MCAP file, or the
// first record is not a Header.
ScanResult ScanMcap(std::span<const uint8_t> file, const ScanVisitor& visitor);

}  // namespace rockex::recording
