// util::SplitCsvLine: plain cells, quoted cells with commas and doubled
// quotes, empty cells, a CRLF line end.
#include "util/csv.h"

#include <gtest/gtest.h>

namespace rockex::util {
namespace {

using Cells = std::vector<std::string>;

TEST(SplitCsvLine, PlainAndEmptyCells) {
  EXPECT_EQ(SplitCsvLine("a,b,,c"), (Cells{"a", "b", "", "c"}));
  EXPECT_EQ(SplitCsvLine(""), (Cells{""}));
  EXPECT_EQ(SplitCsvLine("x,"), (Cells{"x", ""}));
}

TEST(SplitCsvLine, QuotedCellsKeepCommasAndDoubledQuotes) {
  EXPECT_EQ(SplitCsvLine(R"(1,"rock not in the bucket; a, b",3)"),
            (Cells{"1", "rock not in the bucket; a, b", "3"}));
  EXPECT_EQ(SplitCsvLine(R"("say ""hi""",z)"), (Cells{R"(say "hi")", "z"}));
}

TEST(SplitCsvLine, DropsACarriageReturnAtTheEnd) { EXPECT_EQ(SplitCsvLine("a,b\r"), (Cells{"a", "b"})); }

}  // namespace
}  // namespace rockex::util
