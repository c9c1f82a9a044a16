// Rocks: lengths equal the requested characteristic length, shapes are
// valid Box2D polygons, random rocks are seeded.
#include "sim/rock.h"

#include <gtest/gtest.h>

namespace rockex::sim {
namespace {

TEST(Rock, TrainingRocksHaveTheirNominalLengths) {
  EXPECT_NEAR(NamedRock("train_small").length_m, 0.10, 1e-12);
  EXPECT_NEAR(NamedRock("train_large").length_m, 0.18, 1e-12);
  EXPECT_NEAR(PolygonDiameter(NamedRock("train_small").vertices_m), 0.10, 1e-12);
  EXPECT_NEAR(PolygonDiameter(NamedRock("train_large").vertices_m), 0.18, 1e-12);
}

TEST(Rock, EveryNamedRockIsValid) {
  ASSERT_GE(NamedRockIds().size(), 4u);
  for (const std::string& id : NamedRockIds()) {
    const RockSpec rock = NamedRock(id);
    EXPECT_EQ(rock.id, id);
    EXPECT_NO_THROW(ValidateRock(rock)) << id;
  }
}

TEST(Rock, RandomRockLengthEqualsRequestedLength) {
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const double length = 0.05 + 0.169 * static_cast<double>(seed) / 49.0;
    const RockSpec rock = RandomRock(seed, length);
    EXPECT_NEAR(PolygonDiameter(rock.vertices_m), length, 1e-12) << seed;
    EXPECT_NEAR(rock.length_m, length, 1e-15);
    EXPECT_GE(rock.vertices_m.size(), 4u);
    EXPECT_LE(rock.vertices_m.size(), 8u);
    EXPECT_NO_THROW(ValidateRock(rock)) << seed;
  }
}

TEST(Rock, RandomRockIsSeeded) {
  const RockSpec a = RandomRock(7, 0.12), b = RandomRock(7, 0.12), c = RandomRock(8, 0.12);
  EXPECT_EQ(a.vertices_m, b.vertices_m);
  EXPECT_NE(a.vertices_m, c.vertices_m);
  EXPECT_EQ(a.id, "random_7");
}

TEST(Rock, ResolveRandomDrawsLengthFromSeedInRange) {
  const RockSpec r = ResolveRock("random", 3);
  EXPECT_GE(r.length_m, 0.08);
  EXPECT_LE(r.length_m, 0.20);
  EXPECT_NEAR(ResolveRock("random", 3, 0.07).length_m, 0.07, 1e-15);
  EXPECT_EQ(ResolveRock("train_small", 3).id, "train_small");
}

TEST(Rock, BadInputThrows) {
  EXPECT_THROW(NamedRock("boulder"), std::invalid_argument);
  EXPECT_THROW(RandomRock(1, 0.04), std::invalid_argument);
  EXPECT_THROW(RandomRock(1, 0.30), std::invalid_argument);
  RockSpec bad = NamedRock("train_small");
  bad.length_m = 0.12;  // no longer the diameter
  EXPECT_THROW(ValidateRock(bad), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::sim
