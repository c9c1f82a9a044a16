// rockex-cli-requires: rockex_sim
// `rockex render`: draws a simulated scene to a PNG, optionally after pushing
// the bucket forward through the soil, so a person sees what rig_sim does.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "cli/command.h"
#include "sim/render.h"
#include "sim/world.h"

namespace {

struct RenderArgs {
  std::string soil = "flat";
  std::string rock = "train_large";
  std::uint64_t seed = 1;
  std::string out = "scene.png";
  double push_m = 0.0;
  double speed_mps = 0.02;
  double rock_x_m = 0.60;
  int width_px = 1200;
  std::string cache_dir;
};

int Run(const RenderArgs& a) {
  using namespace rockex::sim;
  WorldConfig config;
  config.cache_dir = a.cache_dir;
  World world(config);
  Scenario scenario;
  scenario.soil = ParseSoilCondition(a.soil);
  scenario.rock_id = a.rock;
  scenario.seed = a.seed;
  scenario.rock_x_m = a.rock_x_m;
  const ResetResult reset = world.Reset(scenario);
  if (!reset.settled) std::cerr << "rockex render: warning: the scene did not settle\n";

  RenderOptions options;
  options.width_px = a.width_px;
  Pose2 target = reset.bucket_start;
  const double dt_s = 1.0 / 125.0;
  const auto steps = static_cast<long>(std::ceil(a.push_m / (a.speed_mps * dt_s)));
  for (long k = 0; k <= steps; ++k) {
    const GroundTruthState s = world.State();
    if (k % 25 == 0 || k == steps) {
      options.rock_trajectory_m.push_back({s.rock.x_m, s.rock.z_m});
      options.bucket_trajectory_m.push_back({s.bucket.x_m, s.bucket.z_m});
    }
    if (k == steps) break;
    target.x_m = reset.bucket_start.x_m + std::min(a.push_m, (k + 1) * a.speed_mps * dt_s);
    world.Step(target, dt_s);
  }
  RenderPng(world, options, a.out);
  const GroundTruthState s = world.State();
  std::printf("%s: soil %s rock %s (%.3f m) seed %llu, t %.2f s: rock x %.4f z %.4f theta %.3f, bucket x %.4f z %.4f, "
              "in bucket %s, clearance %.4f m\n",
              a.out.c_str(), a.soil.c_str(), reset.rock.id.c_str(), reset.rock.length_m,
              static_cast<unsigned long long>(a.seed), s.time_s, s.rock.x_m, s.rock.z_m, s.rock.theta_rad,
              s.bucket.x_m, s.bucket.z_m, s.rock_in_bucket ? "yes" : "no", s.rock_clearance_m);
  return 0;
}

const rockex::cli::Registrar kRender{
    "render", "draw a simulated rig scene (soil, rock, bucket) to a PNG",
    [](CLI::App& sub, const rockex::util::CommonOptions&) {
      auto args = std::make_shared<RenderArgs>();
      sub.add_option("--soil", args->soil, "soil condition")->check(CLI::IsMember({"flat", "disturbed"}));
      sub.add_option("--rock", args->rock, "rock id (train_small, train_large, other_*, random)");
      sub.add_option("--seed", args->seed, "scenario seed");
      sub.add_option("--out", args->out, "PNG file to write");
      sub.add_option("--push-m", args->push_m, "drive the bucket forward this far first (m)")
          ->check(CLI::Range(0.0, 1.0));
      sub.add_option("--speed-mps", args->speed_mps, "bucket speed while pushing (m/s)")
          ->check(CLI::Range(0.001, 1.0));
      sub.add_option("--rock-x-m", args->rock_x_m, "initial rock centroid x (m)");
      sub.add_option("--width-px", args->width_px, "image width (px)")->check(CLI::Range(100, 8000));
      sub.add_option("--cache-dir", args->cache_dir, "directory for settled-soil cache files");
      return [args] { return Run(*args); };
    }};

}  // namespace
