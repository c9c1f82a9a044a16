// Validate: a strict check of an MCAP file against the specification, for
// `rockex mcap validate` and the tests. Checks: magic at both ends; Header
// first; every record complete; chunk records, sizes and CRCs; chunk time
// ranges; Message Indexes after each chunk cover exactly its messages
// (channel, log time, offset); messages and channels refer to records
// defined before them; Data End and its CRC; summary grouped by opcode,
// holding every Schema and Channel (identical to the data section's), one
// Chunk Index per chunk matching it field by field, Statistics matching the
// counts; Summary Offsets pointing at their groups; Footer offsets and CRC.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "recording/mcap_types.h"

namespace rockex::recording {

struct ValidationReport {
  bool ok() const { return errors.empty(); }
  std::vector<std::string> errors;   // each names the offset concerned
  bool has_summary = false;
  uint64_t file_bytes = 0;
  uint64_t message_count = 0;
  uint64_t chunk_count = 0;
  uint64_t schema_count = 0;
  uint64_t channel_count = 0;
  uint64_t message_start_time_ns = 0;
  uint64_t message_end_time_ns = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
  std::map<uint16_t, Channel> channels;
  std::map<uint16_t, Schema> schemas;
};

// Never throws on file content (problems are errors in the report); throws
// McapError when the file cannot be opened.
ValidationReport Validate(const std::string& path);

}  // namespace rockex::recording
