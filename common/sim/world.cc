// World: Box2D scene construction, soil settling, kinematic bucket driving
// and ground truth. Box2D works in centimetres (kBox2dUnitsPerMeter).
#include "sim/world.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>

#include <box2d/box2d.h>

#include "sim/random.h"
#include "sim/soil_cache.h"

namespace rockex::sim {
namespace {

constexpr double kU = kBox2dUnitsPerMeter;
constexpr double kWallThickness_m = 0.05;
// Grains closer than this to the rock or a bucket plate are removed at reset.
constexpr double kPlacementMargin_m = 0.0005;
// Box2D's density is mass per area; the mass unit is arbitrary (the bucket is
// kinematic, so only density ratios and gravity matter): 1 unit = 1 g/cm^3.
constexpr double kDensityScale = 1e-3;
constexpr int kSettleCheckSubsteps = 12;
constexpr double kRockSettleMin_s = 0.25;

float U(double metres) { return static_cast<float>(metres * kU); }
double M(float units) { return static_cast<double>(units) / kU; }

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

b2PolygonShape ToShape(const Polygon2& polygon_m) {
  b2Vec2 v[b2_maxPolygonVertices];
  const int n = static_cast<int>(polygon_m.size());
  for (int i = 0; i < n; ++i) v[i].Set(U(polygon_m[i][0]), U(polygon_m[i][1]));
  b2PolygonShape shape;
  shape.Set(v, n);
  return shape;
}

// Target surface profile (relative height) for the initial grain layout.
struct Mound {
  double centre_m, width_m, height;
};

std::vector<Mound> Mounds(const WorldConfig& c, SoilCondition soil, std::uint64_t seed) {
  std::vector<Mound> mounds;
  if (soil != SoilCondition::kDisturbed) return mounds;
  SplitMix64 rng(MixSeed(seed, 11));
  const int count = 2 + static_cast<int>(rng.Next() % 3);
  for (int k = 0; k < count; ++k) {
    const double centre = rng.Uniform(0.1, 0.9) * c.pit.length_m;
    const double width = rng.Uniform(0.04, 0.12);
    const double height = rng.Uniform(0.3, 1.0) * c.soil.mound_height_fraction;
    mounds.push_back({centre, width, height});
  }
  return mounds;
}

// Grains on a jittered hexagonal grid, filled under the profile: every grid
// site is ranked by z / h(x) and the grain_count lowest-ranked sites are used.
std::vector<GrainState> LayoutGrains(const WorldConfig& c, SoilCondition soil, std::uint64_t seed) {
  const double r_max = c.soil.radius_max_m;
  const double s = 2.1 * r_max;
  const double row = s * std::sqrt(3.0) / 2.0;
  const std::vector<Mound> mounds = Mounds(c, soil, seed);
  auto profile = [&](double x) {
    double h = 1.0;
    for (const Mound& m : mounds) h += m.height * std::exp(-0.5 * std::pow((x - m.centre_m) / m.width_m, 2));
    return h;
  };
  struct Site {
    double rank, x, z;
    std::size_t index;
  };
  std::vector<Site> sites;
  for (int j = 0;; ++j) {
    const double z = 0.5 * s + j * row;
    if (z + r_max > c.pit.wall_height_m - s) break;
    const double offset = (j % 2) ? 0.5 * s : 0.0;
    for (int i = 0;; ++i) {
      const double x = 0.5 * s + offset + i * s;
      if (x + 0.5 * s > c.pit.length_m) break;
      sites.push_back({z / profile(x), x, z, sites.size()});
    }
  }
  const auto n = static_cast<std::size_t>(c.soil.grain_count);
  if (sites.size() < n) throw std::invalid_argument("WorldConfig: pit too small for soil.grain_count");
  std::stable_sort(sites.begin(), sites.end(), [](const Site& a, const Site& b) { return a.rank < b.rank; });
  sites.resize(n);
  std::sort(sites.begin(), sites.end(), [](const Site& a, const Site& b) { return a.index < b.index; });

  SplitMix64 rng(MixSeed(seed, 10));
  std::vector<GrainState> grains;
  grains.reserve(n);
  for (const Site& site : sites) {
    const double r = rng.Uniform(c.soil.radius_min_m, r_max);
    const double free = 0.6 * (0.5 * s - r);
    const double dx = rng.Uniform(-free, free), dz = rng.Uniform(-free, free);
    grains.push_back({U(site.x + dx), U(site.z + dz), 0.0f, 0.0f, 0.0f, 0.0f, U(r)});
  }
  return grains;
}

}  // namespace

struct World::Impl {
  explicit Impl(WorldConfig c) : config(std::move(c)), cache(config.cache_dir) {}

  WorldConfig config;
  SoilCache cache;
  std::unique_ptr<b2World> world;
  std::vector<b2Body*> grains;
  b2Body* rock = nullptr;
  b2Body* bucket = nullptr;
  b2Body* pit = nullptr;
  RockSpec rock_spec;
  double commanded_time_s = 0.0;
  std::uint64_t substeps = 0;

  void NewWorld() {
    grains.clear();
    rock = nullptr;
    bucket = nullptr;
    pit = nullptr;
    world = std::make_unique<b2World>(b2Vec2(0.0f, static_cast<float>(-kGravity_mps2 * kU)));
    world->SetAllowSleeping(true);
    world->SetContinuousPhysics(config.solver.continuous_collision);
    b2BodyDef def;
    pit = world->CreateBody(&def);
    b2FixtureDef fd;
    fd.friction = static_cast<float>(config.material.pit_friction);
    const double L = config.pit.length_m, H = config.pit.wall_height_m, t = kWallThickness_m;
    b2PolygonShape box;
    box.SetAsBox(U(0.5 * L + t), U(0.5 * t), b2Vec2(U(0.5 * L), U(-0.5 * t)), 0.0f);
    fd.shape = &box;
    pit->CreateFixture(&fd);
    box.SetAsBox(U(0.5 * t), U(0.5 * (H + t)), b2Vec2(U(-0.5 * t), U(0.5 * (H - t))), 0.0f);
    pit->CreateFixture(&fd);
    box.SetAsBox(U(0.5 * t), U(0.5 * (H + t)), b2Vec2(U(L + 0.5 * t), U(0.5 * (H - t))), 0.0f);
    pit->CreateFixture(&fd);
  }

  void AddGrain(const GrainState& g) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(g.x, g.y);
    def.angle = g.angle;
    def.linearVelocity.Set(g.vx, g.vy);
    def.angularVelocity = g.omega;
    def.angularDamping = static_cast<float>(config.soil.angular_damping_per_s);
    b2Body* body = world->CreateBody(&def);
    b2CircleShape circle;
    circle.m_radius = g.radius;
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.density = static_cast<float>(config.soil.density_kg_m3 * kDensityScale);
    fd.friction = static_cast<float>(config.soil.friction);
    fd.restitution = 0.0f;
    body->CreateFixture(&fd);
    body->GetUserData().pointer = grains.size() + 1;  // 1-based index into grains (0: not a grain)
    grains.push_back(body);
  }

  // Grains the pit holds up: those touching the pit (floor, walls), and
  // grains touching those, and so on, through grain-grain contacts only (not
  // through the bucket or the rock). Soil a lifted bucket carries, heaped
  // past its mouth line and so outside BucketInteriorWorld, is not among
  // them; soil still connected to the pit's soil (a bucket still in the
  // ground) is.
  std::vector<char> PitSupportedGrains() const {
    std::vector<char> held(grains.size(), 0);
    std::vector<std::size_t> frontier;
    auto visit = [&](const b2ContactEdge* e) {
      for (; e; e = e->next) {
        if (!e->contact->IsTouching()) continue;
        const std::uintptr_t id = e->other->GetUserData().pointer;
        if (id == 0 || held[id - 1]) continue;  // 0: the rock or the bucket
        held[id - 1] = 1;
        frontier.push_back(id - 1);
      }
    };
    visit(pit->GetContactList());
    while (!frontier.empty()) {
      const std::size_t i = frontier.back();
      frontier.pop_back();
      visit(grains[i]->GetContactList());
    }
    return held;
  }

  void AddRock(const Pose2& pose) {
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position.Set(U(pose.x_m), U(pose.z_m));
    def.angle = static_cast<float>(pose.theta_rad);
    def.bullet = config.material.rock_is_bullet;
    rock = world->CreateBody(&def);
    b2PolygonShape shape = ToShape(rock_spec.vertices_m);
    b2FixtureDef fd;
    fd.shape = &shape;
    fd.density = static_cast<float>(config.material.rock_density_kg_m3 * kDensityScale);
    fd.friction = static_cast<float>(config.material.rock_friction);
    rock->CreateFixture(&fd);
  }

  void AddBucket(const Pose2& pose) {
    b2BodyDef def;
    def.type = b2_kinematicBody;
    def.position.Set(U(pose.x_m), U(pose.z_m));
    def.angle = static_cast<float>(pose.theta_rad);
    def.allowSleep = false;
    bucket = world->CreateBody(&def);
    for (const Polygon2& plate : config.bucket.plates_m) {
      b2PolygonShape shape = ToShape(plate);
      b2FixtureDef fd;
      fd.shape = &shape;
      fd.friction = static_cast<float>(config.material.bucket_friction);
      bucket->CreateFixture(&fd);
    }
  }

  void Substep() {
    world->Step(static_cast<float>(config.solver.substep_s), config.solver.velocity_iterations,
                config.solver.position_iterations);
  }

  // Mass-weighted RMS speed of the dynamic bodies, m/s.
  double RmsSpeed() const {
    double mv2 = 0.0, m = 0.0;
    for (const b2Body* b = world->GetBodyList(); b; b = b->GetNext()) {
      if (b->GetType() != b2_dynamicBody) continue;
      const b2Vec2 v = b->GetLinearVelocity();
      mv2 += b->GetMass() * (static_cast<double>(v.x) * v.x + static_cast<double>(v.y) * v.y);
      m += b->GetMass();
    }
    return m > 0.0 ? std::sqrt(mv2 / m) / kU : 0.0;
  }

  // Steps until RmsSpeed < threshold (checked every kSettleCheckSubsteps)
  // after min_s; returns {settled, simulated seconds}.
  std::pair<bool, double> Settle(double min_s, double max_s) {
    const double h = config.solver.substep_s;
    const auto max_steps = static_cast<std::uint64_t>(std::ceil(max_s / h));
    const auto min_steps = static_cast<std::uint64_t>(std::ceil(min_s / h));
    for (std::uint64_t k = 1; k <= max_steps; ++k) {
      Substep();
      if (k >= min_steps && k % kSettleCheckSubsteps == 0 && RmsSpeed() < config.soil.settle_rms_speed_mps) {
        return {true, static_cast<double>(k) * h};
      }
    }
    return {false, static_cast<double>(max_steps) * h};
  }

  std::shared_ptr<const SoilSnapshot> SettledSoil(SoilCondition soil, std::uint64_t seed, ResetResult& result) {
    const std::string key = SoilKey(config, soil, seed);
    if (auto snap = cache.Find(key)) {
      result.soil_from_cache = true;
      return snap;
    }
    const auto start = std::chrono::steady_clock::now();
    NewWorld();
    for (const GrainState& g : LayoutGrains(config, soil, seed)) AddGrain(g);
    auto snap = std::make_shared<SoilSnapshot>();
    std::tie(snap->settled, snap->settle_sim_s) = Settle(config.soil.settle_min_s, config.soil.settle_max_s);
    snap->grains.reserve(grains.size());
    for (const b2Body* b : grains) {
      const b2Vec2 p = b->GetPosition(), v = b->GetLinearVelocity();
      snap->grains.push_back({p.x, p.y, b->GetAngle(), v.x, v.y, b->GetAngularVelocity(),
                              b->GetFixtureList()->GetShape()->m_radius});
    }
    world.reset();
    grains.clear();
    cache.Store(key, snap);
    result.soil_settle_wall_s = Seconds(start);
    return snap;
  }

  Pose2 BodyPose(const b2Body* b) const {
    const b2Vec2 p = b->GetPosition();
    return Pose2{M(p.x), M(p.y), static_cast<double>(b->GetAngle())};
  }

  Polygon2 BucketInteriorWorld() const { return TransformPolygon(BodyPose(bucket), config.bucket.interior_m); }

};

namespace {

// Lowest z of the convex polygon's boundary on the vertical line x
// (x clamped to the polygon's x-range).
double LowerBoundaryAt(const Polygon2& poly, double x) {
  double lo = std::numeric_limits<double>::infinity();
  double xmin = lo, xmax = -lo;
  for (const Point2& p : poly) {
    xmin = std::min(xmin, p[0]);
    xmax = std::max(xmax, p[0]);
  }
  x = std::clamp(x, xmin, xmax);
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point2& a = poly[i];
    const Point2& b = poly[(i + 1) % poly.size()];
    const double x0 = std::min(a[0], b[0]), x1 = std::max(a[0], b[0]);
    if (x < x0 || x > x1) continue;
    const double z = (x1 - x0) < 1e-12 ? std::min(a[1], b[1]) : a[1] + (b[1] - a[1]) * (x - a[0]) / (b[0] - a[0]);
    lo = std::min(lo, z);
  }
  return lo;
}

bool Overlaps(const Polygon2& poly, const GrainState& g) {
  return InsideConvex(poly, {M(g.x), M(g.y)}, -(M(g.radius) + kPlacementMargin_m));
}

void RequireFinite(const Pose2& p, const char* what) {
  if (!std::isfinite(p.x_m) || !std::isfinite(p.z_m) || !std::isfinite(p.theta_rad)) {
    throw std::invalid_argument(std::string(what) + ": pose must be finite");
  }
}

}  // namespace

World::World(WorldConfig config) {
  ValidateConfig(config);
  ValidateBucket(config.bucket);
  impl_ = std::make_unique<Impl>(std::move(config));
}
World::~World() = default;
World::World(World&&) noexcept = default;
World& World::operator=(World&&) noexcept = default;

ResetResult World::Reset(const Scenario& sc) {
  const auto start = std::chrono::steady_clock::now();
  Impl& w = *impl_;
  const WorldConfig& c = w.config;
  RockSpec rock = ResolveRock(sc.rock_id, sc.seed, sc.random_rock_length_m);
  ValidateRock(rock);
  if (!std::isfinite(sc.rock_x_m) || sc.rock_x_m - 0.5 * rock.length_m < 0.0 ||
      sc.rock_x_m + 0.5 * rock.length_m > c.pit.length_m) {
    throw std::invalid_argument("Scenario: rock_x_m must leave half a rock length to each wall");
  }
  if (!(sc.rock_buried_fraction >= 0.0 && sc.rock_buried_fraction <= 1.0)) {
    throw std::invalid_argument("Scenario: rock_buried_fraction must be in [0, 1]");
  }
  if (!std::isfinite(sc.rock_theta_rad)) throw std::invalid_argument("Scenario: rock_theta_rad must be finite");
  if (sc.bucket_start) RequireFinite(*sc.bucket_start, "Scenario.bucket_start");

  ResetResult result;
  const std::shared_ptr<const SoilSnapshot> soil = w.SettledSoil(sc.soil, sc.seed, result);
  result.soil_settle_sim_s = soil->settle_sim_s;
  const std::vector<GrainState>& all = soil->grains;

  auto surface_in = [&](double x0, double x1) {
    double top = 0.0;
    for (const GrainState& g : all) {
      if (M(g.x) >= x0 && M(g.x) <= x1) top = std::max(top, M(g.y) + M(g.radius));
    }
    return top;
  };

  // Rock pose: rock_buried_fraction of its vertical extent below the surface.
  const Polygon2 rotated = TransformPolygon(Pose2{0.0, 0.0, sc.rock_theta_rad}, rock.vertices_m);
  double xmin = 1e9, xmax = -1e9, zmin = 1e9, zmax = -1e9;
  for (const Point2& p : rotated) {
    xmin = std::min(xmin, p[0]);
    xmax = std::max(xmax, p[0]);
    zmin = std::min(zmin, p[1]);
    zmax = std::max(zmax, p[1]);
  }
  const double surface_z = surface_in(sc.rock_x_m + xmin, sc.rock_x_m + xmax);
  const double bottom_z = surface_z - sc.rock_buried_fraction * (zmax - zmin);
  const Pose2 rock_pose{sc.rock_x_m, bottom_z - zmin, sc.rock_theta_rad};
  const Polygon2 rock_world = TransformPolygon(rock_pose, rock.vertices_m);

  const double bucket_x = sc.rock_x_m - 0.30;
  const Pose2 bucket_pose =
      sc.bucket_start ? *sc.bucket_start : DefaultBucketStart(sc.rock_x_m, surface_in(bucket_x - 0.02, bucket_x + 0.02));
  std::vector<Polygon2> plates;
  for (const Polygon2& p : c.bucket.plates_m) plates.push_back(TransformPolygon(bucket_pose, p));

  // Disturbed soil: a void behind (60 %) or in front of the rock.
  double void_x0 = 0.0, void_x1 = -1.0, void_floor_z = 0.0;
  if (sc.soil == SoilCondition::kDisturbed && c.soil.void_width_m > 0.0) {
    SplitMix64 rng(MixSeed(sc.seed, 12));
    const bool behind = rng.Uniform() < 0.6;
    const double width = rng.Uniform(0.5, 1.0) * c.soil.void_width_m;
    const double gap = rng.Uniform(0.0, 0.02);
    void_x0 = behind ? sc.rock_x_m + xmin - gap - width : sc.rock_x_m + xmax + gap;
    void_x1 = void_x0 + width;
    const double local = surface_in(void_x0, void_x1);
    void_floor_z = local - rng.Uniform(0.5, 1.0) * c.soil.void_depth_fraction * local;
  }

  w.NewWorld();
  w.rock_spec = rock;
  for (const GrainState& g : all) {
    if (Overlaps(rock_world, g)) continue;
    if (M(g.x) >= void_x0 && M(g.x) <= void_x1 && M(g.y) > void_floor_z) continue;
    bool in_plate = false;
    for (const Polygon2& p : plates) in_plate = in_plate || Overlaps(p, g);
    if (in_plate) continue;
    w.AddGrain(g);
  }
  w.AddRock(rock_pose);
  w.AddBucket(bucket_pose);
  const auto [settled, rock_settle_s] = w.Settle(kRockSettleMin_s, c.soil.settle_max_s);
  w.commanded_time_s = 0.0;
  w.substeps = 0;

  result.settled = soil->settled && settled;
  result.rock_settle_sim_s = rock_settle_s;
  result.rock = rock;
  result.bucket_start = bucket_pose;
  result.soil_surface_z_m = surface_z;
  result.grain_count = static_cast<int>(w.grains.size());
  result.state = State();
  result.total_wall_s = Seconds(start);
  return result;
}

void World::Step(const Pose2& target, double dt_s) {
  Impl& w = *impl_;
  if (!w.world) throw std::logic_error("World::Step before Reset");
  if (!(dt_s > 0.0 && dt_s <= 1.0)) throw std::invalid_argument("World::Step: dt_s must be in (0, 1]");
  RequireFinite(target, "World::Step");
  const double h = w.config.solver.substep_s;
  w.commanded_time_s += dt_s;
  const auto goal = static_cast<std::uint64_t>(std::floor(w.commanded_time_s / h + 1e-6));
  if (goal <= w.substeps) return;
  const std::uint64_t n = goal - w.substeps;
  const double span_s = static_cast<double>(n) * h;
  const Pose2 now = w.BodyPose(w.bucket);
  w.bucket->SetLinearVelocity(b2Vec2(static_cast<float>((target.x_m - now.x_m) * kU / span_s),
                                     static_cast<float>((target.z_m - now.z_m) * kU / span_s)));
  w.bucket->SetAngularVelocity(static_cast<float>((target.theta_rad - now.theta_rad) / span_s));
  for (std::uint64_t k = 0; k < n; ++k) w.Substep();
  w.substeps = goal;
}

GroundTruthState World::State() const {
  const Impl& w = *impl_;
  if (!w.world) throw std::logic_error("World::State before Reset");
  GroundTruthState s;
  s.time_s = static_cast<double>(w.substeps) * w.config.solver.substep_s;
  s.rock = w.BodyPose(w.rock);
  s.rock_length_m = w.rock_spec.length_m;
  s.bucket = w.BodyPose(w.bucket);
  const Polygon2 interior = w.BucketInteriorWorld();
  s.rock_in_bucket = InsideConvex(interior, {s.rock.x_m, s.rock.z_m});

  const Polygon2 rock = TransformPolygon(s.rock, w.rock_spec.vertices_m);
  double xmin = 1e9, xmax = -1e9, zmin = 1e9;
  for (const Point2& p : rock) {
    xmin = std::min(xmin, p[0]);
    xmax = std::max(xmax, p[0]);
    zmin = std::min(zmin, p[1]);
  }
  double surface = 0.0;
  const std::vector<char> held = w.PitSupportedGrains();
  for (std::size_t i = 0; i < w.grains.size(); ++i) {
    if (!held[i]) continue;  // carried by the bucket (or the rock), not soil beneath it
    const b2Body* g = w.grains[i];
    const b2Vec2 p = g->GetPosition();
    const Point2 c{M(p.x), M(p.y)};
    const double r = M(g->GetFixtureList()->GetShape()->m_radius);
    if (c[0] + r < xmin || c[0] - r > xmax) continue;
    if (c[1] >= LowerBoundaryAt(rock, c[0]) || InsideConvex(interior, c)) continue;
    surface = std::max(surface, c[1] + r);
  }
  s.rock_clearance_m = zmin - surface;
  return s;
}

Pose2 World::BucketPose() const {
  if (!impl_->world) throw std::logic_error("World::BucketPose before Reset");
  return impl_->BodyPose(impl_->bucket);
}

Pose2 World::RockPose() const {
  if (!impl_->world) throw std::logic_error("World::RockPose before Reset");
  return impl_->BodyPose(impl_->rock);
}

double World::SurfaceHeightAt(double x_m, double half_width_m) const {
  if (!impl_->world) throw std::logic_error("World::SurfaceHeightAt before Reset");
  return SurfaceProfile(x_m, 1.0, 1, half_width_m).at(0);
}

std::vector<double> World::SurfaceProfile(double x0_m, double dx_m, std::size_t n, double half_width_m) const {
  if (!impl_->world) throw std::logic_error("World::SurfaceProfile before Reset");
  if (!std::isfinite(x0_m) || !std::isfinite(dx_m) || !(dx_m > 0.0) || !std::isfinite(half_width_m) ||
      !(half_width_m >= 0.0)) {
    throw std::invalid_argument("World::SurfaceProfile: x0, dx and the half width must be finite, dx > 0, half width >= 0");
  }
  std::vector<double> top(n, 0.0);
  if (n == 0) return top;
  const Polygon2 interior = impl_->BucketInteriorWorld();
  const double last = static_cast<double>(n - 1);
  for (const b2Body* g : impl_->grains) {
    const b2Vec2 p = g->GetPosition();
    const Point2 c{M(p.x), M(p.y)};
    // The samples i with |x0 + i dx - c_x| <= half width, searched one
    // sample wider either side (the test itself is exact).
    const double lo = std::floor((c[0] - half_width_m - x0_m) / dx_m) - 1;
    const double hi = std::ceil((c[0] + half_width_m - x0_m) / dx_m) + 1;
    if (hi < 0 || lo > last) continue;
    bool checked = false;
    for (auto i = static_cast<std::size_t>(std::max(0.0, lo)); i <= static_cast<std::size_t>(std::min(last, hi)); ++i) {
      if (std::abs(c[0] - (x0_m + static_cast<double>(i) * dx_m)) > half_width_m) continue;
      if (!checked) {
        if (InsideConvex(interior, c)) break;
        checked = true;
      }
      top[i] = std::max(top[i], c[1] + M(g->GetFixtureList()->GetShape()->m_radius));
    }
  }
  return top;
}

std::vector<GrainView> World::Grains() const {
  std::vector<GrainView> out;
  out.reserve(impl_->grains.size());
  for (const b2Body* g : impl_->grains) {
    const b2Vec2 p = g->GetPosition();
    out.push_back({M(p.x), M(p.y), M(g->GetFixtureList()->GetShape()->m_radius)});
  }
  return out;
}

Polygon2 World::RockPolygon() const {
  if (!impl_->rock) return {};
  return TransformPolygon(impl_->BodyPose(impl_->rock), impl_->rock_spec.vertices_m);
}

std::vector<Polygon2> World::BucketPlates() const {
  std::vector<Polygon2> out;
  if (!impl_->bucket) return out;
  const Pose2 pose = impl_->BodyPose(impl_->bucket);
  for (const Polygon2& p : impl_->config.bucket.plates_m) out.push_back(TransformPolygon(pose, p));
  return out;
}

Polygon2 World::BucketInterior() const {
  if (!impl_->bucket) return {};
  return impl_->BucketInteriorWorld();
}

const WorldConfig& World::Config() const { return impl_->config; }
const RockSpec& World::Rock() const { return impl_->rock_spec; }
std::uint64_t World::SubstepCount() const { return impl_->substeps; }
std::size_t World::CachedSoilCount() const { return impl_->cache.MemoryEntries(); }

}  // namespace rockex::sim
