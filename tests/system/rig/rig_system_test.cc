// The simulated rig end to end: rockex-rig_sim, rockex-arm_driver (sim
// backend, lock-step over DDS) and rockex-mocap_bridge (NatNet over UDP) as
// separate processes. Resetting through the rpc and pushing the bucket
// through the soil behind the rock with RELATIVE commands: (a) the rock moves
// and the RockPose stream, stamped at step ends, matches GroundTruth within
// 4 sigma of the configured mocap noise; (b) the same seed twice gives
// identical ground truth sample for sample, another seed does not.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include "rig_harness.h"

namespace rockex::test {
namespace {
using namespace std::chrono_literals;

constexpr double kNoiseM = 0.001;
constexpr double kNoiseRad = 0.01;

struct EpisodeLog {
  RigClient::ResetResult reset;
  std::vector<rockex_GroundTruth> truth;  // this episode's, from the reset's on
  std::vector<rockex_RockPose> poses;     // stamped after the reset, up to the last completion
  rockex_BucketState end{};
};

// Reset, then five 1 s RELATIVE pushes of 3 cm along x (15 cm: the cutting
// edge starts 9 cm behind the small rock's rear face).
EpisodeLog RunEpisode(RigClient& client, uint32_t episode, uint64_t seed) {
  EpisodeLog log;
  const std::size_t truth0 = client.truth.size();
  log.reset = client.Reset(episode, "train_small", seed, 90s);
  EXPECT_TRUE(log.reset.ok) << log.reset.error;
  if (!log.reset.ok) return log;
  const std::size_t poses0 = client.poses.size();
  for (int k = 0; k < 5; ++k) {
    auto done = client.Relative(0.03, 0.0, 0.0, 1.0, 60s);
    EXPECT_TRUE(done) << "command " << k << " of episode " << episode << " did not complete: "
                      << (client.last_state ? client.last_state->reason : "no state");
    if (!done) return log;
    log.end = *done;
  }
  // Everything up to the last completion's stamp has been published before
  // the feedback that completed it; give the streams a moment to arrive.
  const int64_t end_ns = log.end.stamp_ns;
  client.DrainUntil(
      [&] {
        bool truth_in = false, pose_in = false;
        for (std::size_t i = truth0; i < client.truth.size(); ++i) truth_in |= client.truth[i].stamp_ns == end_ns;
        for (std::size_t i = poses0; i < client.poses.size(); ++i) pose_in |= client.poses[i].stamp_ns == end_ns;
        return truth_in && pose_in;
      },
      10s);
  for (std::size_t i = truth0; i < client.truth.size(); ++i) {
    if (client.truth[i].episode == episode) log.truth.push_back(client.truth[i]);
  }
  for (std::size_t i = poses0; i < client.poses.size(); ++i) {
    const auto& p = client.poses[i];
    if (p.stamp_ns > log.reset.truth.stamp_ns && p.stamp_ns <= end_ns) log.poses.push_back(p);
  }
  return log;
}

TEST(RigSystem, MocapTracksTheRockAndTheSameSeedReproducesTheEpisode) {
  const std::string rig = "systest-" + std::to_string(getpid());
  RigProcessOptions o;
  o.rig = rig;
  o.work_dir = (std::filesystem::temp_directory_path() / ("rockex-rig-system-" + std::to_string(getpid()))).string();
  o.rig_sim_args = {"--small", "--rock", "train_small", "--seed", "3", "--truth-every-steps", "1", "--body-id", "4",
                    "--mocap-noise-m", std::to_string(kNoiseM), "--mocap-noise-rad", std::to_string(kNoiseRad),
                    "--mocap-seed", "11", "--render-dir", o.work_dir + "/render"};
  o.bridge_args = {"--body-id", "4"};
  RigProcesses procs(o);
  RigClient client(rig);
  ASSERT_TRUE(client.Connect(60s)) << "rig did not come up; logs in " << o.work_dir;

  const EpisodeLog a = RunEpisode(client, 1, 3);
  const EpisodeLog b = RunEpisode(client, 2, 3);
  const EpisodeLog c = RunEpisode(client, 3, 4);
  ASSERT_FALSE(HasFailure()) << "logs in " << o.work_dir;

  // Reset replies and episode events.
  EXPECT_NEAR(a.reset.reply.rock_length_m, 0.10, 1e-9);
  EXPECT_NEAR(a.reset.reply.rock_x_m, 0.45, 0.01);  // --small default
  EXPECT_GT(a.reset.reply.soil_surface_z_m, 0.03);
  std::map<uint32_t, rockex_EpisodeEvent> begins;
  for (const auto& e : client.events) {
    if (e.kind == rockex_EPISODE_BEGIN) begins[e.episode] = e;
  }
  ASSERT_EQ(begins.count(3), 1u);
  EXPECT_EQ(begins[3].seed, 4u);
  EXPECT_STREQ(begins[3].rock_id, "train_small");
  EXPECT_STREQ(begins[3].scenario, "flat");

  // The bucket went where it was told: 5 x 3 cm.
  EXPECT_NEAR(a.end.x_m - a.reset.idle.x_m, 0.15, 1e-6);
  EXPECT_NEAR(a.end.z_m - a.reset.idle.z_m, 0.0, 1e-6);

  // (a) The rock moved, and mocap saw it.
  ASSERT_GT(a.truth.size(), 600u);  // 625 steps + the reset's sample
  const auto& t0 = a.truth.front();
  const auto& t1 = a.truth.back();
  const double moved_m = std::hypot(t1.rock_x_m - t0.rock_x_m, t1.rock_z_m - t0.rock_z_m);
  EXPECT_GT(moved_m, 0.005) << "rock moved " << moved_m << " m";
  std::map<int64_t, const rockex_GroundTruth*> truth_at;
  for (const auto& t : a.truth) truth_at[t.stamp_ns] = &t;
  int matched = 0, valid = 0;
  double max_err_m = 0, max_err_rad = 0;
  for (const auto& p : a.poses) {
    ASSERT_EQ(p.body_id, 4);
    auto it = truth_at.find(p.stamp_ns);
    ASSERT_NE(it, truth_at.end()) << "RockPose stamp " << p.stamp_ns << " is not the end of a servo step";
    ++matched;
    if (!p.tracking_valid) continue;
    ++valid;
    const auto& t = *it->second;
    max_err_m = std::max({max_err_m, std::abs(p.x_m - t.rock_x_m), std::abs(p.z_m - t.rock_z_m)});
    max_err_rad = std::max(max_err_rad, std::abs(std::remainder(p.theta_rad - t.rock_theta_rad, 2 * M_PI)));
  }
  // 120 Hz of 5 s rig time = 600 frames (the idle flushes add up to 5).
  EXPECT_GE(matched, 590);
  EXPECT_EQ(valid, matched);  // no dropouts configured
  EXPECT_LT(max_err_m, 4 * kNoiseM);
  EXPECT_LT(max_err_rad, 4 * kNoiseRad);
  EXPECT_GT(max_err_m, 0.5 * kNoiseM);  // the noise is there
  std::printf("rock moved %.4f m; %d RockPose matched to GroundTruth, max error %.5f m / %.5f rad; reset %.2f s "
              "settle wall; end stamp %.3f s\n",
              moved_m, matched, max_err_m, max_err_rad, a.reset.reply.settle_wall_s, a.end.stamp_ns * 1e-9);
  const auto& last_pose = a.poses.back();
  EXPECT_EQ(last_pose.stamp_ns, a.end.stamp_ns) << "no frame stamped at the end of the last command";
  EXPECT_NEAR(std::hypot(last_pose.x_m - a.poses.front().x_m, last_pose.z_m - a.poses.front().z_m), moved_m,
              6 * kNoiseM);

  // (b) Same seed, same commands: identical truth sample for sample (rig
  // time relative to the reset); another seed differs.
  ASSERT_EQ(a.truth.size(), b.truth.size());
  for (std::size_t i = 0; i < a.truth.size(); ++i) {
    const auto &x = a.truth[i], &y = b.truth[i];
    ASSERT_EQ(x.stamp_ns - a.truth[0].stamp_ns, y.stamp_ns - b.truth[0].stamp_ns) << i;
    ASSERT_EQ(x.rock_x_m, y.rock_x_m) << i;
    ASSERT_EQ(x.rock_z_m, y.rock_z_m) << i;
    ASSERT_EQ(x.rock_theta_rad, y.rock_theta_rad) << i;
    ASSERT_EQ(x.bucket_x_m, y.bucket_x_m) << i;
    ASSERT_EQ(x.rock_clearance_m, y.rock_clearance_m) << i;
    ASSERT_EQ(x.rock_in_bucket, y.rock_in_bucket) << i;
  }
  ASSERT_EQ(a.truth.size(), c.truth.size());
  bool differs = false;
  for (std::size_t i = 0; i < a.truth.size(); ++i) {
    differs = differs || a.truth[i].rock_x_m != c.truth[i].rock_x_m || a.truth[i].rock_z_m != c.truth[i].rock_z_m;
  }
  EXPECT_TRUE(differs);

  EXPECT_EQ(procs.Stop(), 0);
  // Renders of each reset and episode end.
  EXPECT_TRUE(std::filesystem::exists(o.work_dir + "/render/ep00001_begin.png"));
  EXPECT_TRUE(std::filesystem::exists(o.work_dir + "/render/ep00002_end.png"));
  if (!HasFailure()) std::filesystem::remove_all(o.work_dir);
}

}  // namespace
}  // namespace rockex::test
