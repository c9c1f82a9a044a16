// Rocks for the simulator: named fixed shapes (the paper's two training rocks
// and a few "other rocks") and seeded random convex shapes.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "sim/polygon.h"
#include "sim/pose2.h"

namespace rockex::sim {

// Smallest and largest characteristic length the simulator accepts (the
// paper's rocks are 5 cm and 22 cm, Fig. 8).
inline constexpr double kMinRockLength_m = 0.05;
inline constexpr double kMaxRockLength_m = 0.22;

// A convex polygon rock in its body frame. vertices_m are counter-clockwise,
// 3..8 of them (Box2D's polygon limit), with the polygon's area centroid at
// the origin, so the rock pose (x, z, theta) is the pose of its centroid.
// length_m is the characteristic length lambda_r: the longest dimension, i.e.
// the largest distance between two vertices (PolygonDiameter(vertices_m)).
struct RockSpec {
  std::string id;
  double length_m = 0.0;
  std::vector<Point2> vertices_m;
};

// Ids accepted by NamedRock, in a fixed order:
//   "train_small" 0.10 m, "train_large" 0.18 m   (the two training rocks)
//   "other_small" 0.05 m, "other_flat" 0.14 m, "other_round" 0.12 m,
//   "other_large" 0.22 m                          ("other rocks", Table II)
const std::vector<std::string>& NamedRockIds();

// The named rock `id`. Throws std::invalid_argument for an unknown id.
RockSpec NamedRock(std::string_view id);

// A random convex rock with 5..8 vertices, aspect ratio (width / length)
// in [0.45, 0.95], scaled so that PolygonDiameter == length_m exactly (to
// rounding). Same seed and length -> identical vertices. id is
// "random_<seed>". Throws std::invalid_argument unless
// kMinRockLength_m <= length_m <= kMaxRockLength_m.
RockSpec RandomRock(std::uint64_t seed, double length_m);

// Resolves a scenario's rock choice: a named id, or "random" -> RandomRock(seed,
// length_m) where length_m <= 0 means a length drawn from the seed, uniform in
// [0.08, 0.20] m. Throws std::invalid_argument for an unknown id.
RockSpec ResolveRock(std::string_view id, std::uint64_t seed, double length_m = 0.0);

// Throws std::invalid_argument unless `rock` is usable by the simulator:
// 3..8 vertices, convex counter-clockwise, centroid at the origin (1e-9 m),
// length_m within [kMinRockLength_m, kMaxRockLength_m] and equal to the
// vertices' diameter (1e-6 m).
void ValidateRock(const RockSpec& rock);

}  // namespace rockex::sim
