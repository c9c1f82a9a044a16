// Tests of util::QuotePrefix: short text is quoted whole, long text is cut to
// the limit with its size, and no control byte survives.
#include "util/quote.h"

#include <gtest/gtest.h>

#include <string>

namespace rockex::util {
namespace {

TEST(QuotePrefix, ShortPrintableTextIsQuotedWhole) {
  EXPECT_EQ(QuotePrefix("x_rb,z_rb"), "'x_rb,z_rb'");
  EXPECT_EQ(QuotePrefix(""), "''");
}

TEST(QuotePrefix, EscapesQuotesBackslashesAndControlBytes) {
  EXPECT_EQ(QuotePrefix("it's"), "'it\\'s'");
  EXPECT_EQ(QuotePrefix("a\\b"), "'a\\\\b'");
  EXPECT_EQ(QuotePrefix("a\tb\r\n"), "'a\\tb\\r\\n'");
  EXPECT_EQ(QuotePrefix(std::string("\x1b[2J\0\x7f", 6)), "'\\x1b[2J\\x00\\x7f'");
  EXPECT_EQ(QuotePrefix("\xc3\xa9"), "'\\xc3\\xa9'");  // UTF-8 is escaped byte by byte
}

TEST(QuotePrefix, LongTextIsCutWithItsSize) {
  const std::string big(20'000'000, 'a');
  const std::string q = QuotePrefix(big, 10);
  EXPECT_EQ(q, "'aaaaaaaaaa'... (20000000 bytes)");
  EXPECT_EQ(QuotePrefix(big).size(), kQuoteMaxChars + 2 + std::string("... (20000000 bytes)").size());
  EXPECT_EQ(QuotePrefix("abc", 3), "'abc'");  // exactly the limit: not cut
  EXPECT_EQ(QuotePrefix("abcd", 0), "''... (4 bytes)");
}

TEST(QuotePrefix, NeverCutsAnEscapeInHalf) {
  // "ab" then \x01 (4 characters escaped): a limit of 5 leaves room for "ab" only.
  EXPECT_EQ(QuotePrefix("ab\x01z", 5), "'ab'... (4 bytes)");
  EXPECT_EQ(QuotePrefix("ab\x01z", 6), "'ab\\x01'... (4 bytes)");
}

TEST(QuotePrefix, BinaryInputGivesOnlyPrintableAscii) {
  std::string binary;
  for (int i = 0; i < 4096; ++i) binary += static_cast<char>((i * 37) & 0xff);
  const std::string q = QuotePrefix(binary);
  EXPECT_LE(q.size(), kQuoteMaxChars + 2 + 32);
  for (const char c : q) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << static_cast<int>(c);
}

}  // namespace
}  // namespace rockex::util
