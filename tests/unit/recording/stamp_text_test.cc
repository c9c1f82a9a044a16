// Tests of recording::SecondsText: every digit of a 19-digit stamp survives
// (a double would print 1797576471.656603813 for the first value).
#include "recording/stamp_text.h"

#include <gtest/gtest.h>

#include <cstdint>

namespace rockex::recording {
namespace {

TEST(SecondsText, KeepsEveryDigitOfTheStamp) {
  EXPECT_EQ(SecondsText(1797576471656603765ull), "1797576471.656603765");
  EXPECT_EQ(SecondsText(0), "0.000000000");
  EXPECT_EQ(SecondsText(5), "0.000000005");
  EXPECT_EQ(SecondsText(1'000'000'000), "1.000000000");
  EXPECT_EQ(SecondsText(UINT64_MAX), "18446744073.709551615");
}

}  // namespace
}  // namespace rockex::recording
