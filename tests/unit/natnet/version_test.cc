// NatNetVersion: pairwise (major, minor) comparison, support range, parsing.
#include "natnet/version.h"

#include <gtest/gtest.h>

namespace rockex::natnet {
namespace {

TEST(NatNetVersion, SectionSizesFrom41OnIncluding5x) {
  EXPECT_FALSE((NatNetVersion{3, 0}).HasSectionSizes());
  EXPECT_FALSE((NatNetVersion{3, 9}).HasSectionSizes());  // minor > 1 with major 3: still no sizes
  EXPECT_FALSE((NatNetVersion{4, 0}).HasSectionSizes());
  EXPECT_TRUE((NatNetVersion{4, 1}).HasSectionSizes());
  EXPECT_TRUE((NatNetVersion{4, 4}).HasSectionSizes());
  EXPECT_TRUE((NatNetVersion{5, 0}).HasSectionSizes());  // the `major == 4 && minor >= 1` bug would say false
  EXPECT_TRUE((NatNetVersion{5, 0}).AtLeast(4, 1));
  EXPECT_FALSE((NatNetVersion{4, 0}).AtLeast(4, 1));
}

TEST(NatNetVersion, SupportedRange) {
  EXPECT_FALSE((NatNetVersion{2, 10}).IsSupported());
  EXPECT_TRUE((NatNetVersion{3, 0}).IsSupported());
  EXPECT_TRUE((NatNetVersion{5, 255}).IsSupported());
  EXPECT_FALSE((NatNetVersion{6, 0}).IsSupported());
}

TEST(NatNetVersion, ParsesAndPrints) {
  EXPECT_EQ(ParseNatNetVersion("4.1"), (NatNetVersion{4, 1, 0, 0}));
  EXPECT_EQ(ParseNatNetVersion("3.1.2.3"), (NatNetVersion{3, 1, 2, 3}));
  EXPECT_EQ(ToString(NatNetVersion{5, 0, 1, 2}), "5.0.1.2");
  for (const char* bad : {"", "4", "4.", ".1", "4.1.0.0.0", "4.x", "256.0", "-1.0", "4 .1"}) {
    EXPECT_THROW(ParseNatNetVersion(bad), std::invalid_argument) << bad;
  }
}

}  // namespace
}  // namespace rockex::natnet
