// Tests of the flag validators: a plain one-line reason for a value that is
// not a number, not finite, or on the wrong side of 0; good values pass. And
// of the unknown-subcommand scan: the misspelt word is found past the common
// flags and their values, and Parse names it with the nearest command.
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

// An app shaped like `rockex`: common flags, required subcommand.
struct RockexLikeApp {
  CLI::App app{"test", "rockex"};
  CommonOptions common;
  RockexLikeApp() {
    app.require_subcommand(1);
    app.fallthrough();
    AddCommonOptions(app, common);
    app.add_flag("--verbose");
    app.add_subcommand("train", "");
    app.add_subcommand("topics", "");
  }
};

TEST(UnknownSubcommand, FindsTheFirstWordPastFlagsAndTheirValues) {
  RockexLikeApp r;
  const char* a[] = {"rockex", "--rig", "train", "--verbose", "trian", "--data", "x"};
  EXPECT_EQ(UnknownSubcommand(r.app, 7, a), "trian");  // "train" is --rig's value
  const char* b[] = {"rockex", "--domain=3", "topics"};
  EXPECT_EQ(UnknownSubcommand(r.app, 3, b), std::nullopt);
  const char* c[] = {"rockex", "--log-level", "warn"};
  EXPECT_EQ(UnknownSubcommand(r.app, 3, c), std::nullopt);
  const char* d[] = {"rockex", "--", "trian"};
  EXPECT_EQ(UnknownSubcommand(r.app, 3, d), std::nullopt);
  CLI::App flat{"no subcommands", "t"};
  EXPECT_EQ(UnknownSubcommand(flat, 3, d + 0), std::nullopt);
}

TEST(UnknownSubcommand, ParseNamesItAndSuggestsTheNearest) {
  RockexLikeApp r;
  const char* argv[] = {"rockex", "trian", "--data", "x.csv"};
  testing::internal::CaptureStderr();
  const auto code = Parse(r.app, 4, const_cast<char**>(argv));
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, kUsageError);
  EXPECT_EQ(err, "rockex: error: unknown command 'trian'; did you mean 'train'? (see --help)\n");
  RockexLikeApp r2;
  const char* far[] = {"rockex", "xyzzy"};
  testing::internal::CaptureStderr();
  EXPECT_EQ(Parse(r2.app, 2, const_cast<char**>(far)), kUsageError);
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "rockex: error: unknown command 'xyzzy' (see --help)\n");
}

}  // namespace
}  // namespace rockex::util
