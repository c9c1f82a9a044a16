// Nanosecond stamps as decimal seconds, for people: from the integer, so all
// nine fractional digits are the stamp's own (a double keeps only about 16
// significant digits, and a 2026 stamp in ns has 19).
#pragma once

#include <cstdint>
#include <string>

namespace rockex::recording {

// `ns` as "<ns / 1e9>.<ns % 1e9, 9 digits>": 1797576471656603765 ->
// "1797576471.656603765", 5 -> "0.000000005". Exact for every uint64_t.
std::string SecondsText(uint64_t ns);

}  // namespace rockex::recording
