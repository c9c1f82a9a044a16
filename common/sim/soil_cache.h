// Settled soil, kept so that a reset does not re-settle: in memory, and
// optionally in a directory shared between processes.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/config.h"
#include "sim/scenario.h"

namespace rockex::sim {

// One grain exactly as Box2D holds it (internal units: cm, cm/s, rad), so a
// world rebuilt from a snapshot is bit-identical to one built right after
// settling.
struct GrainState {
  float x, y, angle, vx, vy, omega, radius;
};

struct SoilSnapshot {
  std::vector<GrainState> grains;
  bool settled = false;       // false: settle_max_s ran out first
  double settle_sim_s = 0.0;  // simulated settling time
};

// The cache key: every input the settled soil depends on (seed, condition,
// pit, soil, pit friction, solver), floats written exactly (hex).
std::string SoilKey(const WorldConfig& config, SoilCondition soil, std::uint64_t seed);

// Not thread-safe (one World owns one cache).
class SoilCache {
 public:
  // dir empty: memory only.
  explicit SoilCache(std::string dir) : dir_(std::move(dir)) {}

  // The snapshot for `key` from memory, else from dir (then kept in
  // memory), else nullptr. A file that is unreadable or holds another key is
  // ignored.
  std::shared_ptr<const SoilSnapshot> Find(const std::string& key);

  // Keeps `snapshot` in memory and, with a dir, writes it (to a temporary
  // file renamed into place, so a concurrent reader never sees half a file).
  // Returns false when the file could not be written (memory still holds it).
  bool Store(const std::string& key, std::shared_ptr<const SoilSnapshot> snapshot);

  std::size_t MemoryEntries() const { return memory_.size(); }
  void ClearMemory() { memory_.clear(); }

 private:
  std::string PathFor(const std::string& key) const;

  std::string dir_;
  std::map<std::string, std::shared_ptr<const SoilSnapshot>> memory_;
};

}  // namespace rockex::sim
