// What the simulated rig is made of: pit, soil, materials, bucket and solver
// settings. Every field is SI (m, kg/m^3, s); the Box2D scaling is internal.
#pragma once

#include <string>

#include "sim/bucket.h"

namespace rockex::sim {

// Box2D's tolerances (linear slop 0.005 units, max translation 2 units per
// step) are tuned for bodies of about one unit, so the simulator works in
// centimetres internally: 1 Box2D unit = 0.01 m, gravity 981 units/s^2.
inline constexpr double kBox2dUnitsPerMeter = 100.0;
inline constexpr double kGravity_mps2 = 9.81;

// The pit: a floor from x = 0 to x = length_m at z = 0 and two vertical walls
// whose inner faces are x = 0 (rear) and x = length_m (front), wall_height_m
// high. The world origin is the rear inner floor corner.
struct PitConfig {
  double length_m = 1.0;         // 0.3 <= length_m <= 5
  double wall_height_m = 0.40;   // > soil depth; 0.1 <= wall_height_m <= 2
};

// Granular soil: grain_count discs, radius uniform in [radius_min_m,
// radius_max_m], placed on a jittered hexagonal grid (spacing 2.1 radius_max)
// under the target surface profile, then settled under gravity.
// With the defaults the settled soil is about 0.11 m deep (highest grain
// tops at 0.11-0.12 m).
struct SoilConfig {
  int grain_count = 1200;               // 10 <= grain_count <= 20000
  double radius_min_m = 0.004;          // 0.001 <= radius_min_m <= radius_max_m <= 0.03
  double radius_max_m = 0.006;
  double density_kg_m3 = 1400.0;        // solid grain density (rubber/gravel mix)
  double friction = 0.5;                // Coulomb coefficient grain-grain and grain-wall, >= 0
  // Discs roll freely in Box2D (no rolling resistance), which makes a pile
  // flow like a liquid; angular damping (1/s) stands in for rolling
  // resistance so that mounds and voids keep a shape. >= 0.
  double angular_damping_per_s = 20.0;
  // Settling ends when the mass-weighted RMS speed of all dynamic bodies is
  // below settle_rms_speed_mps (checked every 0.05 s) after at least
  // settle_min_s, or fails (ResetResult::settled = false) after settle_max_s.
  double settle_rms_speed_mps = 0.001;  // > 0
  double settle_min_s = 0.5;            // >= 0
  double settle_max_s = 8.0;            // >= settle_min_s
  // Disturbed soil (SoilCondition::kDisturbed): 2..4 Gaussian mounds of up to
  // mound_height_fraction x the mean depth, and a void (grains removed)
  // behind or in front of the rock, void_width_m wide at most
  // void_depth_fraction x the local depth deep.
  double mound_height_fraction = 0.8;   // [0, 2]
  double void_width_m = 0.08;           // >= 0
  double void_depth_fraction = 0.6;     // [0, 1]
};

// Materials of the rock, bucket and pit.
struct MaterialConfig {
  double rock_density_kg_m3 = 2500.0;   // stone; > 0
  double rock_friction = 0.6;           // >= 0
  double bucket_friction = 0.5;         // >= 0
  double pit_friction = 0.5;            // >= 0
  // Makes the rock a Box2D bullet (continuous collision against grains).
  // Off by default: grains are >= 8 mm wide and move < 1 mm per substep, and
  // bullets resting in a pile cost many time-of-impact sub-steps.
  bool rock_is_bullet = false;
};

// Integrator. Physics always advances in fixed substeps of substep_s
// (a servo period that is not a multiple of it is accumulated, see
// World::Step).
struct SolverConfig {
  double substep_s = 1.0 / 240.0;       // (0, 0.02]
  int velocity_iterations = 8;          // >= 1
  int position_iterations = 3;          // >= 1
  // Box2D continuous collision (time of impact) of dynamic bodies against the
  // pit and the bucket. Off by default (about 15 % faster): the plates are
  // thick enough without it, since a grain or plate point moving at 1 m/s
  // advances 0.42 cm per substep, less than the 0.6 cm cutting-edge tip and
  // the 1.2 cm plates (tested at 0.1 m/s plus a curl).
  bool continuous_collision = false;
};

struct WorldConfig {
  PitConfig pit;
  SoilConfig soil;
  MaterialConfig material;
  SolverConfig solver;
  BucketGeometry bucket = DefaultBucket();
  // Settled soil is cached in memory per (seed, soil condition, pit, soil,
  // material, solver); with a non-empty cache_dir it is also stored there as
  // soil_<hash>.bin and loaded by later processes. The directory must exist.
  std::string cache_dir;
};

// Throws std::invalid_argument when a field is outside the range written
// beside it.
void ValidateConfig(const WorldConfig& config);

// A configuration for fast tests: a 0.6 m pit with 0.30 m walls and 450
// grains (about 0.07 m of soil), everything else default.
WorldConfig SmallTestConfig();

}  // namespace rockex::sim
