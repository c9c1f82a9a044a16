// One episode's initial conditions for the simulated rig.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "sim/pose2.h"

namespace rockex::sim {

enum class SoilCondition {
  kFlat,       // settled level soil
  kDisturbed,  // seeded mounds plus a void beside the rock (Table II "disturbed soil")
};

// "flat" / "disturbed"; ParseSoilCondition throws std::invalid_argument for
// anything else.
const char* ToString(SoilCondition soil);
SoilCondition ParseSoilCondition(const std::string& text);

struct Scenario {
  SoilCondition soil = SoilCondition::kFlat;
  // A NamedRockIds() id, or "random" (shape from `seed`, length
  // random_rock_length_m, or drawn from the seed in [0.08, 0.20] m when <= 0).
  std::string rock_id = "train_large";
  double random_rock_length_m = 0.0;
  // Seeds the grain layout (radii, jitter), the mounds and the void, and a
  // random rock's shape. The settled soil depends only on (seed, soil, config).
  std::uint64_t seed = 1;
  // Rock centroid x (m, world), initial orientation, and how deep it starts:
  // the fraction of its vertical extent below the local soil surface, [0, 1].
  double rock_x_m = 0.60;
  double rock_theta_rad = 0.0;
  double rock_buried_fraction = 0.4;
  // Initial capture-point pose. nullopt: DefaultBucketStart, i.e. 0.30 m
  // behind the rock (x_rb = x_rock - x_bucket = +0.30 m), 0.02 m above the local soil surface
  // (highest grain top within +-0.02 m), so that the cutting edge tip is
  // 0.026 m and the floor's underside 0.032 m below it, theta_b = 0. Grains
  // where the bucket plates go are removed at reset.
  std::optional<Pose2> bucket_start;
};

// Capture point behind the rock for the default start: x = rock_x - 0.30 m,
// z = surface_z + 0.02 m, theta = 0.
Pose2 DefaultBucketStart(double rock_x_m, double surface_z_m);

}  // namespace rockex::sim
