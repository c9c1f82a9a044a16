// Range checks for the simulator configuration.
#include "sim/config.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rockex::sim {
namespace {
void Require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("WorldConfig: ") + what);
}
bool In(double v, double lo, double hi) { return std::isfinite(v) && v >= lo && v <= hi; }
}  // namespace

void ValidateConfig(const WorldConfig& c) {
  Require(In(c.pit.length_m, 0.3, 5.0), "pit.length_m must be in [0.3, 5]");
  Require(In(c.pit.wall_height_m, 0.1, 2.0), "pit.wall_height_m must be in [0.1, 2]");
  const SoilConfig& s = c.soil;
  Require(s.grain_count >= 10 && s.grain_count <= 20000, "soil.grain_count must be in [10, 20000]");
  Require(In(s.radius_min_m, 0.001, 0.03) && In(s.radius_max_m, s.radius_min_m, 0.03),
          "soil radii must satisfy 0.001 <= radius_min_m <= radius_max_m <= 0.03");
  Require(In(s.density_kg_m3, 1.0, 1e5), "soil.density_kg_m3 must be in [1, 1e5]");
  Require(In(s.friction, 0.0, 10.0), "soil.friction must be >= 0");
  Require(In(s.angular_damping_per_s, 0.0, 1e4), "soil.angular_damping_per_s must be >= 0");
  Require(In(s.settle_rms_speed_mps, 1e-9, 10.0), "soil.settle_rms_speed_mps must be > 0");
  Require(In(s.settle_min_s, 0.0, 1e4) && In(s.settle_max_s, s.settle_min_s, 1e4),
          "soil settle times must satisfy 0 <= settle_min_s <= settle_max_s");
  Require(In(s.mound_height_fraction, 0.0, 2.0), "soil.mound_height_fraction must be in [0, 2]");
  Require(In(s.void_width_m, 0.0, c.pit.length_m), "soil.void_width_m must be in [0, pit length]");
  Require(In(s.void_depth_fraction, 0.0, 1.0), "soil.void_depth_fraction must be in [0, 1]");
  const MaterialConfig& m = c.material;
  Require(In(m.rock_density_kg_m3, 1.0, 1e5), "material.rock_density_kg_m3 must be in [1, 1e5]");
  Require(In(m.rock_friction, 0.0, 10.0) && In(m.bucket_friction, 0.0, 10.0) && In(m.pit_friction, 0.0, 10.0),
          "material frictions must be >= 0");
  Require(In(c.solver.substep_s, 1e-5, 0.02), "solver.substep_s must be in (0, 0.02]");
  Require(c.solver.velocity_iterations >= 1 && c.solver.velocity_iterations <= 100,
          "solver.velocity_iterations must be in [1, 100]");
  Require(c.solver.position_iterations >= 1 && c.solver.position_iterations <= 100,
          "solver.position_iterations must be in [1, 100]");
}

WorldConfig SmallTestConfig() {
  WorldConfig c;
  c.pit.length_m = 0.6;
  c.pit.wall_height_m = 0.30;
  c.soil.grain_count = 450;
  return c;
}

}  // namespace rockex::sim
