// Tests of the flag validators: a plain one-line reason for a value that is
// not a number, not finite, or on the wrong side of 0; good values pass.
#include "util/cli.h"

#include <gtest/gtest.h>

#include <string>

namespace rockex::util {
namespace {

std::string Check(const CLI::Validator& v, std::string text) { return v(text); }

TEST(CliValidators, PositiveAcceptsNumbersAboveZeroOnly) {
  const CLI::Validator v = Positive();
  for (const char* ok : {"1", "0.5", "1e-9", "64", "3.0"}) EXPECT_EQ(Check(v, ok), "") << ok;
  EXPECT_EQ(Check(v, "0"), "must be a number > 0, not '0'");
  for (const char* bad : {"-1", "nan", "inf", "abc", ""}) {
    const std::string why = Check(v, bad);
    EXPECT_NE(why.find("must be a number > 0"), std::string::npos) << bad << ": " << why;
    EXPECT_EQ(why.find("1.79"), std::string::npos) << why;  // no 1.8e308 range
  }
}

TEST(CliValidators, NonNegativeAcceptsZero) {
  const CLI::Validator v = NonNegative();
  for (const char* ok : {"0", "0.0", "2"}) EXPECT_EQ(Check(v, ok), "") << ok;
  EXPECT_EQ(Check(v, "-0.1"), "must be a number >= 0, not '-0.1'");
  EXPECT_NE(Check(v, "nan"), "");
}

TEST(CliValidators, AFlagWithAValidatorFailsParsingWithTheReason) {
  CLI::App app{"test", "t"};
  double x = 1.0;
  app.add_option("--x", x)->check(Positive());
  const char* argv[] = {"t", "--x", "0"};
  try {
    app.parse(3, argv);
    FAIL() << "parsed";
  } catch (const CLI::ValidationError& e) {
    EXPECT_NE(std::string(e.what()).find("must be a number > 0, not '0'"), std::string::npos) << e.what();
  }
  const char* good[] = {"t", "--x", "2.5"};
  app.parse(3, good);
  EXPECT_EQ(x, 2.5);
}

}  // namespace
}  // namespace rockex::util
