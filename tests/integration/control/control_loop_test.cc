// The event-driven control loop across real processes: rockex-model_server
// (a small model trained here), rockex-estimator, rockex-optimizer and
// rockex-arm_driver --backend loopback, with this test as the mocap (a rock
// that stays put, its frames delayed 30 ms and stamped on the rig clock).
// Checks: one command in flight at a time (the arm never refuses one as
// busy), an estimate per step for the command just completed (predict only
// on the step where tracking is lost), the stages progress to DONE; and once the model server is killed, the estimate goes
// stale and every later command is a STOP, ending in FAILED.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <deque>
#include <filesystem>
#include <functional>
#include <thread>

#include "dds/endpoint.h"
#include "dds/types.h"
#include "gp/model_file.h"
#include "gp/rock_motion_model.h"
#include "integration/control/synthetic_model.h"
#include "process.h"

namespace rockex::test {
namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr const char* kRig = "ctl";

std::string TrainModel(const std::filesystem::path& dir) {
  Eigen::MatrixXd x, y;
  StillRockData(80, 7, x, y);
  gp::FitOptions fit;
  fit.restarts = 1;
  fit.max_evaluations = 40;
  gp::RockMotionFitResult r = gp::FitRockMotionModel(x, y, fit);
  if (!r.ok) throw std::runtime_error("fit failed: " + r.error);
  const std::string path = (dir / "still_rock.pb").string();
  gp::SaveModelFile(path, *r.model, gp::ModelProvenance{});
  return path;
}

struct Seen {
  enum Kind { kCommand, kEstimate, kState, kBucket };
  Kind kind;
  std::size_t index;
};

class ControlLoopTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() / ("rockex_control_" + std::to_string(getpid()));
    std::filesystem::create_directories(dir_);
    model_ = TrainModel(dir_);
    const std::string domain = std::to_string(TestDomain());
    auto common = [&](std::vector<std::string> v) {
      v.insert(v.end(), {"--domain", domain, "--rig", kRig});
      return v;
    };
    server_ = std::make_unique<Process>(common({BinPath("rockex-model_server"), "--model", model_, "--server-id", "ms1"}),
                                        std::vector<std::string>{}, (dir_ / "model_server.log").string());
    arm_ = std::make_unique<Process>(common({BinPath("rockex-arm_driver"), "--backend", "loopback", "--start-x", "0.3",
                                             "--start-z", "0.0", "--idle-state-period-s", "0.2"}),
                                     std::vector<std::string>{}, (dir_ / "arm_driver.log").string());
    estimator_ = std::make_unique<Process>(
        common({BinPath("rockex-estimator"), "--pose-wait-s", "3", "--predict-timeout-ms", "800"}),
        std::vector<std::string>{}, (dir_ / "estimator.log").string());
    optimizer_ = std::make_unique<Process>(
        common({BinPath("rockex-optimizer"), "--predict-timeout-ms", "800", "--step-timeout-s", "8"}),
        std::vector<std::string>{}, (dir_ / "optimizer.log").string());

    p_ = std::make_unique<dds::Participant>(TestDomain());
    const std::string part = dds::RigPartition(kRig);
    poses_ = std::make_unique<dds::Writer<rockex_RockPose>>(*p_, part, dds::profile::Sensor(64));
    episodes_ = std::make_unique<dds::Writer<rockex_EpisodeEvent>>(*p_, part, dds::profile::Status(4));
    commands_ = std::make_unique<dds::Reader<rockex_BucketCommand>>(*p_, part, dds::profile::Command());
    estimates_ = std::make_unique<dds::Reader<rockex_RockEstimate>>(*p_, part, dds::profile::Status(64));
    states_ = std::make_unique<dds::Reader<rockex_ControllerState>>(*p_, part, dds::profile::Status(64));
    buckets_ = std::make_unique<dds::Reader<rockex_BucketState>>(*p_, part, dds::profile::Sensor(256));
  }

  void TearDown() override {
    for (auto* proc : {optimizer_.get(), estimator_.get(), arm_.get(), server_.get()}) {
      if (proc != nullptr && proc->Running()) proc->Signal(SIGTERM);
    }
    for (auto* proc : {optimizer_.get(), estimator_.get(), arm_.get(), server_.get()}) {
      if (proc != nullptr) proc->Wait(5s);
    }
    if (HasFailure()) {
      std::printf("logs kept in %s\n", dir_.c_str());
    } else {
      std::filesystem::remove_all(dir_);
    }
  }

  // Moves samples in, feeds the mocap, until `done` or the timeout.
  bool Pump(const std::function<bool()>& done, std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    while (Clock::now() < deadline) {
      // Estimates before commands: estimate k is written before command k+1,
      // so when both wait in the queues this records them in causal order.
      for (auto& e : estimates_->TakeValid()) {
        ests_.push_back(*e);
        order_.push_back({Seen::kEstimate, ests_.size() - 1});
      }
      for (auto& c : commands_->TakeValid()) {
        cmds_.push_back(*c);
        order_.push_back({Seen::kCommand, cmds_.size() - 1});
        if (on_command_) on_command_(cmds_.back());
      }
      for (auto& b : buckets_->TakeValid()) {
        bucket_states_.push_back(*b);
        order_.push_back({Seen::kBucket, bucket_states_.size() - 1});
        // The mocap frame at this instant, delayed; tracking lost at the end of step `lost_command_`.
        const bool lost = lost_command_ != 0 && b->last_completed_command_id == lost_command_;
        frames_.push_back({Clock::now() + 30ms, b->stamp_ns, !lost});
      }
      for (auto& s : states_->TakeValid()) {
        ctl_.push_back(*s);
        order_.push_back({Seen::kState, ctl_.size() - 1});
      }
      while (!hold_frames_ && !frames_.empty() && frames_.front().due <= Clock::now()) {
        PublishPose(frames_.front().stamp_ns, frames_.front().valid);
        frames_.pop_front();
      }
      if (done()) return true;
      std::this_thread::sleep_for(2ms);
    }
    return false;
  }

  void PublishPose(int64_t stamp_ns, bool valid) {
    rockex_RockPose m{};
    m.body_id = 1;
    m.stamp_ns = stamp_ns;
    m.frame_number = ++frame_;
    m.x_m = rock_x_;
    m.z_m = rock_z_;
    m.theta_rad = 0.05;
    m.tracking_valid = valid;
    poses_->Write(m);
  }

  void Begin(uint32_t episode) {
    rockex_EpisodeEvent e{};
    e.episode = episode;
    e.kind = rockex_EPISODE_BEGIN;
    e.stamp_ns = bucket_states_.empty() ? 0 : bucket_states_.back().stamp_ns;
    episodes_->Write(e);
  }

  bool EpisodeOver(uint32_t episode) const {
    for (const auto& s : ctl_) {
      if (s.episode == episode && (s.stage == rockex_STAGE_DONE || s.stage == rockex_STAGE_FAILED)) return true;
    }
    return false;
  }

  void WaitForServices() {
    ASSERT_TRUE(poses_->WaitForReaders(1, 30s)) << "estimator not up";
    ASSERT_TRUE(episodes_->WaitForReaders(2, 30s)) << "estimator and optimizer not up";
    ASSERT_TRUE(commands_->WaitForWriters(1, 30s)) << "optimizer not up";
    ASSERT_TRUE(buckets_->WaitForWriters(1, 30s)) << "arm driver not up";
    ASSERT_TRUE(Pump([&] { return !bucket_states_.empty(); }, 10s)) << "no BucketState";
  }

  std::filesystem::path dir_;
  std::string model_;
  std::unique_ptr<Process> server_, arm_, estimator_, optimizer_;
  std::unique_ptr<dds::Participant> p_;
  std::unique_ptr<dds::Writer<rockex_RockPose>> poses_;
  std::unique_ptr<dds::Writer<rockex_EpisodeEvent>> episodes_;
  std::unique_ptr<dds::Reader<rockex_BucketCommand>> commands_;
  std::unique_ptr<dds::Reader<rockex_RockEstimate>> estimates_;
  std::unique_ptr<dds::Reader<rockex_ControllerState>> states_;
  std::unique_ptr<dds::Reader<rockex_BucketState>> buckets_;
  std::vector<rockex_BucketCommand> cmds_;
  std::vector<rockex_RockEstimate> ests_;
  std::vector<rockex_ControllerState> ctl_;
  std::vector<rockex_BucketState> bucket_states_;
  std::vector<Seen> order_;
  struct Frame {
    Clock::time_point due;
    int64_t stamp_ns;
    bool valid;
  };
  std::deque<Frame> frames_;
  uint64_t lost_command_ = 0;
  std::function<void(const rockex_BucketCommand&)> on_command_;
  bool hold_frames_ = false;
  uint64_t frame_ = 0;
  double rock_x_ = 0.5, rock_z_ = 0.0;
};

TEST_F(ControlLoopTest, StepsOneCommandAtATimeToDoneThenStopsWhenTheModelServerDies) {
  WaitForServices();
  if (HasFatalFailure()) return;

  // Episode 1: a still rock 20 cm ahead of the bucket; tracking is lost at
  // the end of the first ENGAGE move (the estimator coasts on it).
  on_command_ = [&](const rockex_BucketCommand& c) {
    if (lost_command_ == 0 && c.kind == rockex_COMMAND_RELATIVE) lost_command_ = c.command_id;
  };
  const auto t0 = Clock::now();
  Begin(1);
  ASSERT_TRUE(Pump([&] { return EpisodeOver(1); }, 40s)) << "episode 1 did not end";
  const double episode1_s = std::chrono::duration<double>(Clock::now() - t0).count();
  std::printf("episode 1: %zu commands, %zu estimates in %.2f s wall\n", cmds_.size(), ests_.size(), episode1_s);

  EXPECT_EQ(ctl_.back().stage, rockex_STAGE_DONE) << ctl_.back().reason;
  // Commands strictly increasing. The episode opens with sync STOPs until
  // the estimator answers one: at start-up the estimator may not yet have
  // discovered the optimizer's commands (a STOP completes within a servo
  // tick), and the optimizer then syncs again instead of acting without an
  // estimate. From the first answered sync on, each command follows the
  // estimate of the previous one.
  for (std::size_t i = 1; i < cmds_.size(); ++i) EXPECT_GT(cmds_[i].command_id, cmds_[i - 1].command_id);
  std::size_t first_answered = cmds_.size();
  for (std::size_t i = 0; i < cmds_.size() && first_answered == cmds_.size(); ++i) {
    for (const auto& e : ests_) {
      if (e.command_id == cmds_[i].command_id) first_answered = i;
    }
  }
  ASSERT_LT(first_answered, cmds_.size()) << "no command got an estimate";
  EXPECT_LE(first_answered, 3u) << "the estimator answered only sync " << first_answered + 1;
  for (std::size_t i = 0; i <= first_answered; ++i) {
    EXPECT_EQ(cmds_[i].kind, rockex_COMMAND_STOP) << "command " << cmds_[i].command_id << " moved before any estimate";
  }
  if (first_answered > 0) std::printf("the estimator answered sync %zu\n", first_answered + 1);
  std::map<uint64_t, bool> estimated;
  for (const Seen& s : order_) {
    if (s.kind == Seen::kEstimate) estimated[ests_[s.index].command_id] = true;
    if (s.kind == Seen::kCommand && s.index > first_answered) {
      EXPECT_TRUE(estimated[cmds_[s.index - 1].command_id])
          << "command " << cmds_[s.index].command_id << " issued before the estimate of "
          << cmds_[s.index - 1].command_id;
    }
  }
  for (const auto& b : bucket_states_) {
    EXPECT_EQ(b.last_rejected_command_id, 0u) << "the arm refused a command: " << b.reason;
  }
  // One fresh estimate per completed command from the first answered sync
  // on, from the model server.
  for (std::size_t i = first_answered; i < cmds_.size(); ++i) {
    const auto& c = cmds_[i];
    int n = 0;
    for (const auto& e : ests_) {
      if (e.command_id != c.command_id) continue;
      ++n;
      EXPECT_FALSE(e.stale) << e.reason;
      EXPECT_EQ(e.updated, c.command_id != lost_command_) << e.reason;
      if (c.command_id == lost_command_) {
        EXPECT_NE(std::string(e.reason).find("tracking lost"), std::string::npos) << e.reason;
      }
      EXPECT_NEAR(e.mean[2], 0.05, 1e-3);
    }
    EXPECT_EQ(n, 1) << "estimates for command " << c.command_id;
  }
  bool via_server = false;
  for (const auto& e : ests_) via_server |= std::string(e.model_server_id) == "ms1";
  EXPECT_TRUE(via_server);
  // Stages progress IDLE -> APPROACH -> ENGAGE -> SCOOP -> DONE.
  std::vector<int> stages;
  int engage = 0;
  for (const auto& s : ctl_) {
    if (stages.empty() || stages.back() != s.stage) stages.push_back(s.stage);
    if (s.stage == rockex_STAGE_ENGAGE) {
      ++engage;
      EXPECT_GE(s.round_trips, 1u);
      EXPECT_LE(s.dl_m, 0.02 + 1e-9);
    }
  }
  EXPECT_EQ(stages, (std::vector<int>{rockex_STAGE_IDLE, rockex_STAGE_APPROACH, rockex_STAGE_ENGAGE, rockex_STAGE_SCOOP,
                                      rockex_STAGE_DONE}));
  EXPECT_GE(engage, 2);

  // Episode 2: the rock 20 cm ahead again; kill the model server while the
  // first ENGAGE move is in flight (frames held so the estimator has not
  // predicted yet).
  ASSERT_NE(lost_command_, 0u);
  lost_command_ = 0;
  const std::size_t cmds_before = cmds_.size(), ests_before = ests_.size();
  const auto& last = bucket_states_.back();
  rock_x_ = last.x_m + 0.2;
  rock_z_ = last.z_m;
  uint64_t killed_during = 0;
  on_command_ = [&](const rockex_BucketCommand& c) {
    if (killed_during == 0 && c.kind == rockex_COMMAND_RELATIVE) {
      hold_frames_ = true;
      killed_during = c.command_id;
    }
  };
  Begin(2);
  ASSERT_TRUE(Pump([&] { return killed_during != 0; }, 30s)) << "no ENGAGE move in episode 2";
  server_->Signal(SIGKILL);
  ASSERT_TRUE(server_->Wait(5s).has_value());
  hold_frames_ = false;
  ASSERT_TRUE(Pump([&] { return EpisodeOver(2); }, 30s)) << "episode 2 did not end after the model server died";

  EXPECT_EQ(ctl_.back().stage, rockex_STAGE_FAILED);
  bool saw_stale = false;
  for (std::size_t i = ests_before; i < ests_.size(); ++i) {
    if (ests_[i].command_id < killed_during) continue;
    EXPECT_TRUE(ests_[i].stale) << "estimate for command " << ests_[i].command_id << " after the kill";
    saw_stale |= std::string(ests_[i].reason).find("prediction failed") != std::string::npos;
  }
  EXPECT_TRUE(saw_stale);
  int stops = 0;
  for (std::size_t i = cmds_before; i < cmds_.size(); ++i) {
    if (cmds_[i].command_id <= killed_during) continue;
    EXPECT_EQ(cmds_[i].kind, rockex_COMMAND_STOP) << "a move from a missing prediction: command " << cmds_[i].command_id;
    ++stops;
  }
  EXPECT_GE(stops, 1);
  std::printf("episode 2: killed during command %llu, %d STOPs, final: %s\n",
              static_cast<unsigned long long>(killed_during), stops, ctl_.back().reason);
}

}  // namespace
}  // namespace rockex::test
