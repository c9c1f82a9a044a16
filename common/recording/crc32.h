// CRC-32 as MCAP specifies it (ISO-HDLC / zlib: reflected polynomial
// 0xEDB88320, initial value and final xor 0xFFFFFFFF), incremental and
// combinable, so a writer can checksum a section whose first bytes it
// patches after the rest was written.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace rockex::recording {

// Crc32Update(Crc32Update(0, a), b) == Crc32(a ++ b). Start with crc = 0.
uint32_t Crc32Update(uint32_t crc, const void* data, size_t size_bytes);

inline uint32_t Crc32(std::span<const uint8_t> bytes) { return Crc32Update(0, bytes.data(), bytes.size()); }

// The CRC of a ++ b from crc_a = Crc32(a), crc_b = Crc32(b) and b's length
// (zlib's crc32_combine, by GF(2) matrix squaring: O(log size_b)).
uint32_t Crc32Combine(uint32_t crc_a, uint32_t crc_b, uint64_t size_b);

}  // namespace rockex::recording
