// Tests of util::EditDistance (worked values) and util::NearestName (the
// suggestion a misspelt command gets, and none for a word near nothing).
#include "util/suggest.h"

#include <gtest/gtest.h>

namespace rockex::util {
namespace {

TEST(EditDistance, WorkedValues) {
  EXPECT_EQ(EditDistance("", ""), 0u);
  EXPECT_EQ(EditDistance("", "abc"), 3u);
  EXPECT_EQ(EditDistance("train", "train"), 0u);
  EXPECT_EQ(EditDistance("trian", "train"), 1u);  // one adjacent swap
  EXPECT_EQ(EditDistance("kitten", "sitting"), 3u);
  EXPECT_EQ(EditDistance("ca", "abc"), 3u);  // OSA: no edit of a swapped pair
  EXPECT_EQ(EditDistance("modelinfo", "model-info"), 1u);
}

TEST(NearestName, SuggestsTheClosestCommand) {
  const std::vector<std::string> names{"dataset", "echo", "predict", "topics", "train", "model-info"};
  EXPECT_EQ(NearestName("trian", names), "train");
  EXPECT_EQ(NearestName("topic", names), "topics");
  EXPECT_EQ(NearestName("modelinfo", names), "model-info");
  EXPECT_EQ(NearestName("predcit", names), "predict");
}

TEST(NearestName, NothingForFarWordsOrExactNames) {
  const std::vector<std::string> names{"echo", "train", "mcap"};
  EXPECT_EQ(NearestName("xyzzy", names), std::nullopt);
  EXPECT_EQ(NearestName("train", names), std::nullopt);
  EXPECT_EQ(NearestName("e", names), std::nullopt);  // a 1-byte word is near nothing
  EXPECT_EQ(NearestName("x", {"y"}), std::nullopt);
}

}  // namespace
}  // namespace rockex::util
