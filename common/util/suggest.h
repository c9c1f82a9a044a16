// "Did you mean ...?": the known name nearest a misspelt one, for commands,
// topics and other names a user types.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace rockex::util {

// Optimal-string-alignment edit distance between `a` and `b`: the fewest
// single-byte insertions, deletions, substitutions and swaps of two adjacent
// bytes that turn one into the other ("trian" -> "train": 1). Case-sensitive.
std::size_t EditDistance(std::string_view a, std::string_view b);

// The name in `names` nearest `word` by EditDistance, if that distance is at
// most max(1, word.size() / 3) and smaller than word.size() (so a short word
// is not "near" everything); ties go to the first in `names`. nullopt when
// none is near enough or `word` is in `names` itself.
std::optional<std::string> NearestName(std::string_view word, const std::vector<std::string>& names);

}  // namespace rockex::util
