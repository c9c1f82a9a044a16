// World: determinism, kinematic setpoint tracking, pushing, no tunnelling,
// soil cache equivalence, disturbed soil, ground truth. Uses SmallTestConfig
// (0.6 m pit, 450 grains) so the whole file runs in a few seconds.
#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <unistd.h>

namespace rockex::sim {
namespace {

constexpr double kDt_s = 1.0 / 125.0;

Scenario SmallScenario(std::uint64_t seed = 1, SoilCondition soil = SoilCondition::kFlat) {
  Scenario s;
  s.seed = seed;
  s.soil = soil;
  s.rock_id = "train_small";
  s.rock_x_m = 0.40;  // bucket starts at x = 0.10 (x_rb = 0.30)
  return s;
}

// Drives the bucket forward by push_m at speed_mps (optionally with a curl),
// returning the state after every servo step.
std::vector<GroundTruthState> Push(World& world, const Pose2& start, double push_m, double speed_mps,
                                   double omega_radps = 0.0) {
  std::vector<GroundTruthState> out;
  Pose2 target = start;
  const int steps = static_cast<int>(std::lround(push_m / (speed_mps * kDt_s)));
  for (int k = 0; k < steps; ++k) {
    target.x_m += speed_mps * kDt_s;
    target.theta_rad += omega_radps * kDt_s;
    world.Step(target, kDt_s);
    out.push_back(world.State());
  }
  return out;
}

void ExpectIdentical(const std::vector<GroundTruthState>& a, const std::vector<GroundTruthState>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_EQ(a[k].rock.x_m, b[k].rock.x_m) << "step " << k;
    ASSERT_EQ(a[k].rock.z_m, b[k].rock.z_m) << "step " << k;
    ASSERT_EQ(a[k].rock.theta_rad, b[k].rock.theta_rad) << "step " << k;
    ASSERT_EQ(a[k].bucket.x_m, b[k].bucket.x_m) << "step " << k;
    ASSERT_EQ(a[k].rock_clearance_m, b[k].rock_clearance_m) << "step " << k;
    ASSERT_EQ(a[k].rock_in_bucket, b[k].rock_in_bucket) << "step " << k;
  }
}

double Roughness(const World& world, double x0, double x1) {
  std::vector<double> h;
  for (double x = x0; x <= x1; x += 0.02) h.push_back(world.SurfaceHeightAt(x, 0.01));
  double mean = 0.0;
  for (double v : h) mean += v;
  mean /= static_cast<double>(h.size());
  double var = 0.0;
  for (double v : h) var += (v - mean) * (v - mean);
  return std::sqrt(var / static_cast<double>(h.size()));
}

TEST(World, SameScenarioAndSetpointsGiveBitIdenticalTrajectories) {
  World a(SmallTestConfig()), b(SmallTestConfig());
  const ResetResult ra = a.Reset(SmallScenario(5)), rb = b.Reset(SmallScenario(5));
  ASSERT_TRUE(ra.settled);
  const auto ta = Push(a, ra.bucket_start, 0.15, 0.05, 0.05);
  const auto tb = Push(b, rb.bucket_start, 0.15, 0.05, 0.05);
  ExpectIdentical(ta, tb);
  const auto ga = a.Grains(), gb = b.Grains();
  ASSERT_EQ(ga.size(), gb.size());
  for (std::size_t i = 0; i < ga.size(); ++i) {
    ASSERT_EQ(ga[i].x_m, gb[i].x_m);
    ASSERT_EQ(ga[i].z_m, gb[i].z_m);
  }
}

TEST(World, DifferentSeedsGiveDifferentRockPaths) {
  World a(SmallTestConfig()), b(SmallTestConfig());
  const ResetResult ra = a.Reset(SmallScenario(1)), rb = b.Reset(SmallScenario(2));
  const auto ta = Push(a, ra.bucket_start, 0.15, 0.05);
  const auto tb = Push(b, rb.bucket_start, 0.15, 0.05);
  double max_diff_m = 0.0;
  for (std::size_t k = 0; k < ta.size(); ++k) {
    const double da = ta[k].rock.x_m - ra.state.rock.x_m, db = tb[k].rock.x_m - rb.state.rock.x_m;
    max_diff_m = std::max(max_diff_m, std::abs(da - db));
  }
  EXPECT_GT(max_diff_m, 1e-3);  // the rock displacements differ by more than 1 mm
}

TEST(World, BucketFollowsSetpointsExactly) {
  World w(SmallTestConfig());
  const ResetResult r = w.Reset(SmallScenario());
  EXPECT_NEAR(r.state.bucket.x_m, r.bucket_start.x_m, 1e-6);
  Pose2 target = r.bucket_start;
  for (int k = 0; k < 250; ++k) {
    target.x_m += 0.04 * kDt_s;
    target.z_m += 0.01 * std::sin(0.05 * k) * kDt_s;
    target.theta_rad += 0.2 * kDt_s;
    w.Step(target, kDt_s);
    const GroundTruthState s = w.State();
    ASSERT_NEAR(s.bucket.x_m, target.x_m, 1e-6) << k;
    ASSERT_NEAR(s.bucket.z_m, target.z_m, 1e-6) << k;
    ASSERT_NEAR(s.bucket.theta_rad, target.theta_rad, 1e-6) << k;
  }
}

TEST(World, ServoPeriodIsAccumulatedIntoWholeSubsteps) {
  World w(SmallTestConfig());
  const ResetResult r = w.Reset(SmallScenario());
  for (int k = 0; k < 125; ++k) w.Step(r.bucket_start, kDt_s);  // 1 s at 125 Hz
  EXPECT_EQ(w.SubstepCount(), 240u);
  EXPECT_NEAR(w.State().time_s, 1.0, 1e-12);
  w.Step(r.bucket_start, 0.001);  // shorter than a substep: no physics yet
  EXPECT_EQ(w.SubstepCount(), 240u);
  w.Step(r.bucket_start, 0.0032);  // 1.0042 s -> 241 substeps
  EXPECT_EQ(w.SubstepCount(), 241u);
}

TEST(World, SettledRockStaysPutWhileTheBucketIsStill) {
  // Neither floating up nor sinking: with nothing moving the rock creeps
  // less than 2 mm / 0.02 rad in 1 s (pushes move it by centimetres).
  World w(SmallTestConfig());
  const ResetResult r = w.Reset(SmallScenario(2));
  ASSERT_TRUE(r.settled);
  for (int k = 0; k < 125; ++k) w.Step(r.bucket_start, kDt_s);
  const GroundTruthState s = w.State();
  EXPECT_NEAR(s.rock.x_m, r.state.rock.x_m, 0.002);
  EXPECT_NEAR(s.rock.z_m, r.state.rock.z_m, 0.002);
  EXPECT_NEAR(s.rock.theta_rad, r.state.rock.theta_rad, 0.02);
}

TEST(World, PushingBehindTheRockMovesItForward) {
  World w(SmallTestConfig());
  const ResetResult r = w.Reset(SmallScenario());
  ASSERT_FALSE(r.state.rock_in_bucket);
  const auto t = Push(w, r.bucket_start, 0.20, 0.05);
  EXPECT_GT(t.back().rock.x_m - r.state.rock.x_m, 0.01);  // > 1 cm forward
}

TEST(World, NoGrainTunnelsThroughThePitOrTheBucketPlates) {
  World w(SmallTestConfig());
  Scenario sc = SmallScenario(3);
  const ResetResult r = w.Reset(sc);
  // Lower the bucket 2 cm deeper (its floor then 1.2 cm above the pit floor
  // at the start), then push fast and curl: a hard case.
  Pose2 start = r.bucket_start;
  Pose2 deeper = start;
  for (int k = 1; k <= 100; ++k) {
    deeper.z_m = start.z_m - 0.02 * k / 100.0;
    w.Step(deeper, kDt_s);
  }
  Push(w, deeper, 0.25, 0.10, 0.3);
  const double L = w.Config().pit.length_m;
  const auto grains = w.Grains();
  EXPECT_EQ(static_cast<int>(grains.size()), r.grain_count);
  const auto plates = w.BucketPlates();
  for (const GrainView& g : grains) {
    // Centres inside the pit, overlap with floor and walls under half a radius.
    ASSERT_GE(g.x_m - 0.5 * g.radius_m, 0.0);
    ASSERT_LE(g.x_m + 0.5 * g.radius_m, L);
    ASSERT_GE(g.z_m - 0.5 * g.radius_m, 0.0);
    for (const Polygon2& p : plates) ASSERT_FALSE(InsideConvex(p, {g.x_m, g.z_m})) << g.x_m << " " << g.z_m;
  }
  const Polygon2 rock = w.RockPolygon();
  for (const GrainView& g : grains) ASSERT_FALSE(InsideConvex(rock, {g.x_m, g.z_m}));
}

TEST(World, CachedResetEqualsUncachedReset) {
  World w(SmallTestConfig());
  const ResetResult first = w.Reset(SmallScenario(4));
  EXPECT_FALSE(first.soil_from_cache);
  EXPECT_GT(first.soil_settle_wall_s, 0.0);
  const auto t1 = Push(w, first.bucket_start, 0.12, 0.05);
  const ResetResult second = w.Reset(SmallScenario(4));
  EXPECT_TRUE(second.soil_from_cache);
  EXPECT_EQ(second.soil_settle_wall_s, 0.0);
  EXPECT_EQ(w.CachedSoilCount(), 1u);
  const auto t2 = Push(w, second.bucket_start, 0.12, 0.05);
  ExpectIdentical(t1, t2);
}

TEST(World, DiskCachedResetEqualsUncachedReset) {
  const auto dir = std::filesystem::temp_directory_path() / ("rockex_sim_cache_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  WorldConfig config = SmallTestConfig();
  config.cache_dir = dir.string();
  World writer(config);
  const ResetResult a = writer.Reset(SmallScenario(6, SoilCondition::kDisturbed));
  EXPECT_FALSE(a.soil_from_cache);
  const auto ta = Push(writer, a.bucket_start, 0.10, 0.05);
  World reader(config);  // a new process would look the same: empty memory
  const ResetResult b = reader.Reset(SmallScenario(6, SoilCondition::kDisturbed));
  EXPECT_TRUE(b.soil_from_cache);
  const auto tb = Push(reader, b.bucket_start, 0.10, 0.05);
  ExpectIdentical(ta, tb);
  std::filesystem::remove_all(dir);
}

TEST(World, DisturbedSoilIsRougherThanFlatSoil) {
  Scenario flat = SmallScenario(2);
  flat.rock_x_m = 0.53;                            // rock near the front wall,
  flat.bucket_start = Pose2{0.15, 0.25, 0.0};     // bucket above the soil
  Scenario disturbed = flat;
  disturbed.soil = SoilCondition::kDisturbed;
  World wf(SmallTestConfig()), wd(SmallTestConfig());
  wf.Reset(flat);
  wd.Reset(disturbed);
  const double rf = Roughness(wf, 0.02, 0.44), rd = Roughness(wd, 0.02, 0.44);
  EXPECT_LT(rf, 0.005);      // flat: grain-scale roughness only
  EXPECT_GT(rd, 2.0 * rf);   // disturbed: mounds and a void
}

TEST(World, PartlyBuriedRockHasNegativeClearance) {
  World w(SmallTestConfig());
  Scenario sc = SmallScenario(1);
  sc.rock_buried_fraction = 0.5;
  const ResetResult r = w.Reset(sc);
  const Polygon2 rock = w.RockPolygon();
  double zmin = 1e9, zmax = -1e9;
  for (const Point2& p : rock) {
    zmin = std::min(zmin, p[1]);
    zmax = std::max(zmax, p[1]);
  }
  // About half the rock's height below the surface, within two grain sizes.
  EXPECT_NEAR(r.state.rock_clearance_m, -0.5 * (zmax - zmin), 0.02);
  EXPECT_LT(r.state.rock_clearance_m, 0.0);
  EXPECT_NEAR(r.state.rock_length_m, 0.10, 1e-12);
  EXPECT_NEAR(r.state.time_s, 0.0, 0.0);
}

TEST(World, RockCarriedInALiftedBucketIsInItAndClearOfTheSoil) {
  // The bucket starts with its floor 5 mm under a rock lying on the surface,
  // then lifts 0.10 m: the rock rides in it, clear of the soil.
  World w(SmallTestConfig());
  Scenario sc = SmallScenario(1);
  sc.rock_buried_fraction = 0.0;
  const double surface_z = w.Reset(sc).soil_surface_z_m;
  sc.bucket_start = Pose2{sc.rock_x_m - 0.02, surface_z + 0.035, 0.0};
  const ResetResult r = w.Reset(sc);
  EXPECT_TRUE(r.state.rock_in_bucket);
  Pose2 target = *sc.bucket_start;
  for (int k = 0; k < 125; ++k) {
    target.z_m += 0.10 * kDt_s;
    w.Step(target, kDt_s);
  }
  const GroundTruthState s = w.State();
  EXPECT_TRUE(s.rock_in_bucket);
  EXPECT_NEAR(s.rock.z_m - r.state.rock.z_m, 0.10, 0.01);
  EXPECT_GT(s.rock_clearance_m, 0.08);
}

// A deep dive (capture point ~6 cm under the surface, as the GP controller
// goes) and the campaign's scoop (curl to 0.9 rad, lift 0.15 m): the bucket
// comes up full, soil heaped past its mouth line under the rock. That soil is
// carried, not soil beneath the rock: every rock that ends in the bucket is
// clear of the pit's soil (its lowest point 3 cm above the undisturbed surface).
// Counting every grain outside the interior polygon gave -0.062 m for seed 6.
TEST(World, SoilCarriedInTheBucketIsNotSoilBeneathTheRock) {
  World w(SmallTestConfig());
  int captured = 0;
  for (std::uint64_t seed = 4; seed <= 8; ++seed) {
    Scenario sc = SmallScenario(seed);
    sc.rock_id = seed % 2 ? "train_small" : "train_large";
    const double surface_z = w.Reset(sc).soil_surface_z_m;
    Pose2 p{sc.rock_x_m - 0.25, surface_z + 0.03, 0.0};
    sc.bucket_start = p;
    w.Reset(sc);
    auto move = [&](double dx, double dz, double dtheta, double duration_s) {
      const int n = static_cast<int>(std::lround(duration_s / kDt_s));
      for (int i = 0; i < n; ++i) {
        p.x_m += dx / n;
        p.z_m += dz / n;
        p.theta_rad += dtheta / n;
        w.Step(p, kDt_s);
      }
    };
    for (int k = 0; k < 6; ++k) move(0.02 * std::cos(-0.8), 0.02 * std::sin(-0.8), -0.04, 1.0);
    move(0.02, 0.0, 0.0, 1.0);
    move(0.02, 0.0, 0.35 - p.theta_rad, 2.0);
    move(0.0, 0.05, 0.35, 2.0);
    move(0.0, 0.10, 0.20, 2.0);
    for (int i = 0; i < 125; ++i) w.Step(p, kDt_s);
    const GroundTruthState s = w.State();
    if (!s.rock_in_bucket) continue;
    ++captured;
    double zmin = 1e9;
    for (const Point2& q : w.RockPolygon()) zmin = std::min(zmin, q[1]);
    ASSERT_GT(zmin, surface_z + 0.03) << "seed " << seed << ": the rock is lifted";
    EXPECT_GT(s.rock_clearance_m, 0.03) << "seed " << seed;
  }
  EXPECT_GE(captured, 4);
}

TEST(World, SurfaceProfileIsSurfaceHeightAtEverySample) {
  // Disturbed soil and a bucket pushed into it, so the profile has mounds,
  // the void and grains inside the bucket (which it must leave out).
  Scenario sc = SmallScenario(2, SoilCondition::kDisturbed);
  World w(SmallTestConfig());
  EXPECT_THROW(w.SurfaceProfile(0.0, 0.01, 4), std::logic_error);
  const ResetResult r = w.Reset(sc);
  Push(w, r.bucket_start, 0.08, 0.05);
  const double dx = SmallTestConfig().pit.length_m / 128, x0 = dx / 2;
  const std::vector<double> p = w.SurfaceProfile(x0, dx, 128);
  ASSERT_EQ(p.size(), 128u);
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < p.size(); ++i) {
    ASSERT_EQ(p[i], w.SurfaceHeightAt(x0 + static_cast<double>(i) * dx, 0.01)) << "sample " << i;
    lo = std::min(lo, p[i]);
    hi = std::max(hi, p[i]);
  }
  EXPECT_GT(lo, 0.0) << "soil over the whole floor";
  // Another window: still SurfaceHeightAt's.
  const std::vector<double> narrow = w.SurfaceProfile(x0, dx, 128, dx / 2);
  for (std::size_t i = 0; i < narrow.size(); ++i) {
    ASSERT_EQ(narrow[i], w.SurfaceHeightAt(x0 + static_cast<double>(i) * dx, dx / 2)) << "sample " << i;
  }
  EXPECT_GT(hi - lo, 0.01) << "disturbed soil is not flat";
  // Off the pit: nothing there, the floor.
  EXPECT_EQ(w.SurfaceProfile(-1.0, 0.01, 3), std::vector<double>(3, 0.0));
  EXPECT_TRUE(w.SurfaceProfile(x0, dx, 0).empty());
  EXPECT_THROW(w.SurfaceProfile(x0, 0.0, 4), std::invalid_argument);
  EXPECT_THROW(w.SurfaceProfile(NAN, dx, 4), std::invalid_argument);
  EXPECT_THROW(w.SurfaceProfile(x0, dx, 4, -0.01), std::invalid_argument);
}

TEST(World, BadInputThrows) {
  WorldConfig tiny;
  tiny.pit.length_m = 0.1;
  EXPECT_THROW(World{tiny}, std::invalid_argument);
  World w(SmallTestConfig());
  EXPECT_THROW(w.Step(Pose2{}, kDt_s), std::logic_error);
  EXPECT_THROW(w.State(), std::logic_error);
  Scenario sc = SmallScenario();
  sc.rock_x_m = 0.58;  // the 0.10 m rock would cross the front wall
  EXPECT_THROW(w.Reset(sc), std::invalid_argument);
  sc = SmallScenario();
  sc.rock_id = "nope";
  EXPECT_THROW(w.Reset(sc), std::invalid_argument);
  w.Reset(SmallScenario());
  EXPECT_THROW(w.Step(Pose2{}, 0.0), std::invalid_argument);
  EXPECT_THROW(w.Step(Pose2{NAN, 0.0, 0.0}, kDt_s), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::sim
