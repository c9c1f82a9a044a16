// The simulated rig's physics: a Box2D granular-soil pit, one rock and a
// kinematically driven bucket, advanced in lock-step with servo setpoints.
// Pure library: no logging, no DDS; the only I/O is the optional soil cache
// directory (WorldConfig::cache_dir).
//
// World frame (paper Sec. II, x-z plane): x forward = the digging direction,
// z up, origin at the pit's rear inner floor corner; theta counter-clockwise
// from +x toward +z (pose2.h). Defaults (WorldConfig{}, Scenario{}):
//   pit        1.00 m long (x in [0, 1]), walls 0.40 m high, 0.05 m thick
//   soil       1200 discs, radius 4-6 mm, 1400 kg/m^3, friction 0.5; settled
//              depth about 0.11 m (highest grain tops at z = 0.11-0.12 m);
//              placing the rock and the bucket removes about 110 grains
//   rock       "train_large" (0.18 m, 2500 kg/m^3, friction 0.6), centroid
//              at x = 0.60 m, 40 % of its height below the surface
//   bucket     DefaultBucket() (bucket.h: 0.306 m opening, capture point
//              "bucket_ref" 0.04 m above the floor), capture point at
//              x = 0.30 m (x_rb = +0.30 m), z = surface + 0.02 m, theta_b = 0,
//              i.e. cutting edge 0.14 m behind the rock centroid and about
//              0.026 m deep in the soil
//   solver     substeps of 1/240 s, 8 velocity / 3 position iterations,
//              Box2D units of 1 cm (config.h)
// One World is one rig; it is not thread-safe. Memory: about 1.6 MB of heap
// for the default scene (Box2D bodies, contacts, broad-phase), plus 28 bytes
// per grain per cached soil (34 KB of snapshot, about 55 KB measured with
// the map entry and allocator overhead).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "sim/config.h"
#include "sim/polygon.h"
#include "sim/pose2.h"
#include "sim/rock.h"
#include "sim/scenario.h"

namespace rockex::sim {

// Frame: x forward (digging direction), z up, origin at the pit's rear inner
// floor corner (see PitConfig); all values SI.
struct GroundTruthState {
  double time_s = 0.0;          // simulated time since the end of Reset
  Pose2 rock;                   // rock centroid and orientation
  double rock_length_m = 0.0;   // lambda_r of the rock in the scene
  Pose2 bucket;                 // capture point "bucket_ref" and theta_b
  bool rock_in_bucket = false;  // rock centroid inside the bucket's interior polygon
  // Rock's lowest point minus the soil surface beneath it: the highest grain
  // top among grains that overlap the rock's x-extent, lie below the rock's
  // lower boundary, are not inside the bucket's interior and rest on the pit
  // (a chain of touching grains to its floor or walls; soil a lifted bucket
  // carries, heaped past its mouth line, is not soil beneath the rock); the
  // pit floor, z = 0, when there are none. Negative while the rock is partly
  // buried; > 0 once it is lifted clear of the soil.
  double rock_clearance_m = 0.0;
};

struct ResetResult {
  bool settled = false;            // soil and rock settled within settle_max_s
  bool soil_from_cache = false;
  double soil_settle_sim_s = 0.0;  // simulated time the soil needed (also when cached)
  double soil_settle_wall_s = 0.0; // wall time spent settling soil (0 when cached)
  double rock_settle_sim_s = 0.0;  // simulated time settling rock + soil + bucket
  double total_wall_s = 0.0;       // the whole reset
  RockSpec rock;
  Pose2 bucket_start;
  double soil_surface_z_m = 0.0;   // soil surface at the rock before it was placed
  int grain_count = 0;             // grains in the scene (placement removes some)
  GroundTruthState state;          // State() after the reset (time_s = 0)
};

// A grain as seen by tests and the renderer.
struct GrainView {
  double x_m, z_m, radius_m;
};

class World {
 public:
  // Throws std::invalid_argument for a bad config (ValidateConfig,
  // ValidateBucket). The world is empty until Reset.
  explicit World(WorldConfig config);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  // Builds the scenario: settled soil for (seed, soil, config) from the cache
  // or by settling (cost: about 1-3 s wall for the default pit), then removes
  // the grains where the rock (and, for disturbed soil, the void) and the
  // bucket go, places the rock with rock_buried_fraction of its height below
  // the local surface and settles everything with the bucket held still.
  // Same scenario and config -> bit-identical state, cached or not.
  // Throws std::invalid_argument for a bad scenario (unknown rock, rock_x_m
  // not leaving half a rock length to each wall, buried fraction outside
  // [0, 1], non-finite pose). A failure to settle is reported in
  // ResetResult::settled, not thrown.
  ResetResult Reset(const Scenario& scenario);

  // One servo setpoint: the bucket capture point is to reach `bucket_target`
  // at commanded time T + dt_s. Physics advances in fixed substeps h
  // (SolverConfig::substep_s); the number run is
  //   n = floor((T + dt_s) / h + 1e-6) - (substeps run so far),
  // so a dt_s that is not a multiple of h is accumulated deterministically
  // (dt = 1/125 s, h = 1/240 s: n alternates 1 and 2). Over those n substeps
  // the kinematic bucket moves at the constant linear and angular velocity
  // that lands it exactly on bucket_target (to float rounding, ~1e-7 m);
  // with n = 0 nothing moves and the next call aims at its own target.
  // The bucket is not stopped by the pit (kinematic bodies pass through
  // static ones); keeping it in the workspace is the caller's job.
  // Throws std::invalid_argument for dt_s outside (0, 1] or a non-finite
  // target, std::logic_error before the first Reset.
  void Step(const Pose2& bucket_target, double dt_s);

  // Ground truth now. Throws std::logic_error before the first Reset.
  // Judging the rock (in the bucket, clearance) walks every grain; callers
  // that need only where the bodies are use BucketPose / RockPose.
  GroundTruthState State() const;
  // State().bucket and State().rock without the judgement. Throw
  // std::logic_error before the first Reset.
  Pose2 BucketPose() const;
  Pose2 RockPose() const;

  // Soil surface height (m) at x_m: the highest grain top among grains whose
  // centre is within half_width_m of x_m, excluding grains inside the bucket
  // interior; 0 (the floor) when there are none. SurfaceProfile of one
  // sample (its exceptions).
  double SurfaceHeightAt(double x_m, double half_width_m = 0.01) const;
  // SurfaceHeightAt(x0_m + i dx_m, half_width_m) for i = 0 .. n - 1, in one
  // pass over the grains. (A window narrower than a grain can fall between
  // the centres of a whole column: 1 cm either side never does.) Throws
  // std::invalid_argument unless dx_m > 0, half_width_m >= 0 and all are
  // finite; std::logic_error before Reset.
  std::vector<double> SurfaceProfile(double x0_m, double dx_m, std::size_t n, double half_width_m = 0.01) const;

  // Views for tests and rendering (world frame, SI).
  std::vector<GrainView> Grains() const;
  Polygon2 RockPolygon() const;
  std::vector<Polygon2> BucketPlates() const;
  Polygon2 BucketInterior() const;
  const WorldConfig& Config() const;
  const RockSpec& Rock() const;
  std::uint64_t SubstepCount() const;  // substeps since Reset
  std::size_t CachedSoilCount() const; // soils held in memory

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rockex::sim
