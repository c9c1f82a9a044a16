// Settled-soil cache: memory map plus optional binary files.
#include "sim/soil_cache.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace rockex::sim {
namespace {

constexpr char kMagic[8] = {'R', 'X', 'S', 'O', 'I', 'L', '0', '1'};

std::uint64_t Fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void Hex(std::ostringstream& out, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%a,", v);
  out << buf;
}

}  // namespace

std::string SoilKey(const WorldConfig& c, SoilCondition soil, std::uint64_t seed) {
  std::ostringstream out;
  out << "v1," << ToString(soil) << "," << seed << "," << c.soil.grain_count << ",";
  for (double v : {c.pit.length_m, c.pit.wall_height_m, c.soil.radius_min_m, c.soil.radius_max_m,
                   c.soil.density_kg_m3, c.soil.friction, c.soil.angular_damping_per_s,
                   c.soil.settle_rms_speed_mps, c.soil.settle_min_s, c.soil.settle_max_s,
                   c.soil.mound_height_fraction, c.material.pit_friction, c.solver.substep_s}) {
    Hex(out, v);
  }
  out << c.solver.velocity_iterations << "," << c.solver.position_iterations << ","
      << c.solver.continuous_collision;
  return out.str();
}

std::string SoilCache::PathFor(const std::string& key) const {
  char name[64];
  std::snprintf(name, sizeof name, "soil_%016llx.bin", static_cast<unsigned long long>(Fnv1a(key)));
  return (std::filesystem::path(dir_) / name).string();
}

std::shared_ptr<const SoilSnapshot> SoilCache::Find(const std::string& key) {
  if (auto it = memory_.find(key); it != memory_.end()) return it->second;
  if (dir_.empty()) return nullptr;
  std::ifstream in(PathFor(key), std::ios::binary);
  if (!in) return nullptr;
  char magic[8];
  std::uint64_t key_size = 0, count = 0;
  std::uint8_t settled = 0;
  double settle_sim_s = 0.0;
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(&key_size), sizeof key_size);
  if (!in || std::string(magic, 8) != std::string(kMagic, 8) || key_size != key.size()) return nullptr;
  std::string stored(key_size, '\0');
  in.read(stored.data(), static_cast<std::streamsize>(key_size));
  in.read(reinterpret_cast<char*>(&settled), sizeof settled);
  in.read(reinterpret_cast<char*>(&settle_sim_s), sizeof settle_sim_s);
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  if (!in || stored != key || count > 1000000) return nullptr;
  auto snap = std::make_shared<SoilSnapshot>();
  snap->settled = settled != 0;
  snap->settle_sim_s = settle_sim_s;
  snap->grains.resize(count);
  in.read(reinterpret_cast<char*>(snap->grains.data()), static_cast<std::streamsize>(count * sizeof(GrainState)));
  if (!in) return nullptr;
  memory_[key] = snap;
  return snap;
}

bool SoilCache::Store(const std::string& key, std::shared_ptr<const SoilSnapshot> snapshot) {
  memory_[key] = snapshot;
  if (dir_.empty()) return true;
  const std::string path = PathFor(key);
  const std::string tmp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return false;
    const std::uint64_t key_size = key.size(), count = snapshot->grains.size();
    const std::uint8_t settled = snapshot->settled ? 1 : 0;
    out.write(kMagic, sizeof kMagic);
    out.write(reinterpret_cast<const char*>(&key_size), sizeof key_size);
    out.write(key.data(), static_cast<std::streamsize>(key_size));
    out.write(reinterpret_cast<const char*>(&settled), sizeof settled);
    out.write(reinterpret_cast<const char*>(&snapshot->settle_sim_s), sizeof snapshot->settle_sim_s);
    out.write(reinterpret_cast<const char*>(&count), sizeof count);
    out.write(reinterpret_cast<const char*>(snapshot->grains.data()),
              static_cast<std::streamsize>(count * sizeof(GrainState)));
    if (!out) return false;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    return false;
  }
  return true;
}

}  // namespace rockex::sim
