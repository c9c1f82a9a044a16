// CRC-32 against the standard check value and zlib-style combination.
#include "recording/crc32.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace rockex::recording {
namespace {

TEST(Crc32, CheckValueOf123456789) {
  const std::string s = "123456789";
  EXPECT_EQ(Crc32Update(0, s.data(), s.size()), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
}

TEST(Crc32, EmptyIsZeroAndIncrementalEqualsWhole) {
  EXPECT_EQ(Crc32Update(0, nullptr, 0), 0u);
  std::vector<uint8_t> data(1000);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 37 + 1);
  const uint32_t whole = Crc32(data);
  for (size_t cut : {0u, 1u, 7u, 8u, 9u, 500u, 999u, 1000u}) {
    uint32_t a = Crc32Update(0, data.data(), cut);
    EXPECT_EQ(Crc32Update(a, data.data() + cut, data.size() - cut), whole) << cut;
  }
}

TEST(Crc32, CombineEqualsCrcOfConcatenation) {
  std::vector<uint8_t> data(4099);
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<uint8_t>(i * 11 + 5);
  const uint32_t whole = Crc32(data);
  for (size_t cut : {0u, 1u, 49u, 2048u, 4098u, 4099u}) {
    uint32_t a = Crc32Update(0, data.data(), cut);
    uint32_t b = Crc32Update(0, data.data() + cut, data.size() - cut);
    EXPECT_EQ(Crc32Combine(a, b, data.size() - cut), whole) << cut;
  }
}

}  // namespace
}  // namespace rockex::recording
