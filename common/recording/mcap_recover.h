// Recover: turns an MCAP file cut short (writer killed, disk full, copy
// interrupted) into a complete, indexed one. Every Schema, Channel and
// Message record that is complete in the input is kept, in file order, with
// its ids, sequence and timestamps, including those inside a chunk that was
// still open; the output gets fresh chunks, message indexes and a full
// summary (McapWriter). A complete input is copied the same way.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "recording/mcap_writer.h"

namespace rockex::recording {

struct RecoveryReport {
  uint64_t input_bytes = 0;
  uint64_t used_bytes = 0;          // input prefix holding the records kept
  bool input_complete = false;      // the input had its Data End record
  uint64_t messages = 0;            // written to the output
  uint64_t schemas = 0;
  uint64_t channels = 0;
  uint64_t chunks_complete = 0;     // input chunks that were whole
  uint64_t chunks_salvaged = 0;     // input chunks that were open or cut
  uint64_t orphan_messages = 0;     // dropped: their channel record was lost
  std::vector<std::string> warnings;
};

// Throws std::invalid_argument when `in` and `out` are the same file,
// McapError when `in` is not (a prefix of) an MCAP file or on I/O failure.
RecoveryReport Recover(const std::string& in, const std::string& out, McapWriterOptions options = {});

}  // namespace rockex::recording
