// One line of CSV (RFC 4180 quoting): the cells of `line`, a quoted cell
// may hold commas and doubled quotes ("" for "); the enclosing quotes are
// dropped. No I/O. Used by the tools that read their own CSV outputs back
// (campaign tables) and by the tests.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace rockex::util {

std::vector<std::string> SplitCsvLine(std::string_view line);

}  // namespace rockex::util
