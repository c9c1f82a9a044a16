// Training rows from recordings (paper Sec. V.B; ARCHITECTURE.md "Dataset
// columns"): one row per RELATIVE BucketCommand that the arm driver completed.
//
// For a step k (command id k):
//  - end: the first BucketState with last_completed_command_id == k; its
//    stamp t1 and pose are the arm driver's measurement at the end of the step.
//  - start: the BucketState the driver published just before the first one
//    that names k (active or completed), i.e. the pose at rest when k was
//    accepted; stamp t0. Refused commands (last_rejected_command_id == k
//    before any completion) give no row.
//  - rock: the step-boundary pose at t0 and at t1 (rig/step_sampler.h, the
//    estimator's rule: the tracked frame nearest within max_pose_gap_s, 5 ms),
//    among those recorded in the same episode as the command (after the same
//    EpisodeEvent BEGIN, by the rules of rig/episode_tracker.h: a repeated
//    BEGIN or one whose END came first starts none; a frame stamped before
//    the BEGIN is the previous episode's, wherever it was recorded): a
//    reset advances the rig clock by only 1 ms (a real rig's clock need not
//    advance at all), so the previous episode's last frame is within
//    max_pose_gap_s of the new episode's first step.
//  - xi = [x_rb, z_rb, theta_r, theta_b, lambda_r, phi, dL_b, dtheta_b] with
//    x_rb = x_rock(t0) - x_bucket(t0), z_rb likewise, theta_r = theta_rock(t0),
//    theta_b = theta_bucket(t0), lambda_r the episode's rock length (the
//    EpisodeEvent BEGIN current when the command was recorded; GroundTruth's
//    as a fallback), (phi, dL_b) = eq. 7 of the commanded (dx, dz), dtheta_b
//    as commanded.
//  - y = [x_rb(t1) - x_rb(t0), z_rb(t1) - z_rb(t0), wrap(theta_r(t1) - theta_r(t0))]
//    with x_rb(t1) = x_rock(t1) - x_bucket(t1): the change of the rock's
//    position relative to the bucket.
//  - stage: the ControllerState that decided the command (same command_id,
//    recorded in the same episode) names the controller's stage; with
//    ExtractOptions::stage set, rows of other stages (and commands no
//    ControllerState names, e.g. collect's) are left out and counted. The
//    learning loop keeps the ENGAGE steps: where the controller takes the
//    bucket, which random collection does not cover.
// A step is left out and counted when any RockPose stamped in [t0, t1] has
// tracking_valid false, or no frame near either end is tracked (lost tracking),
// or when no RockPose is within max_pose_gap_s of t0 or t1 (no pose), or
// no rock length is known.
// Messages are fed in log-time order (McapReader's order), files in name
// order (RecordingFileName sorts by rig, time, episode).
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "rig/dataset.h"
#include "rig/episode_tracker.h"
#include "rig/step_sampler.h"

namespace rockex::cli {

struct ExtractOptions {
  double max_pose_gap_s = rig::kStepPoseToleranceS;  // boundary pose tolerance (rig clock), > 0
  std::string command_source;     // "" : every writer's commands; else BucketCommand.source must equal it
  std::string stage;              // "" : every step; else only steps decided in this stage ("engage", ...)
};

struct ExtractCounts {
  uint64_t files = 0;
  uint64_t messages = 0;
  uint64_t undecodable = 0;          // messages of a known topic whose CDR did not decode
  uint64_t relative_commands = 0;    // RELATIVE commands seen (after the source filter)
  uint64_t completed = 0;            // of those, completed by the arm driver
  uint64_t refused = 0;              // refused by the arm driver
  uint64_t incomplete = 0;           // neither (recording ended mid-step, or the state was lost)
  uint64_t lost_tracking = 0;        // completed, left out: tracking lost during the step
  uint64_t no_pose = 0;              // completed, left out: no RockPose near t0 or t1
  uint64_t no_rock_length = 0;       // completed, left out: no episode/ground truth rock length
  uint64_t other_stage = 0;          // completed, left out: decided in another stage (or none) than ExtractOptions::stage
  uint64_t rows = 0;
};

struct ExtractResult {
  rig::Dataset dataset;              // with episode and rock_id columns
  ExtractCounts counts;
  std::vector<int64_t> step_start_ns, step_end_ns;  // t0, t1 per row (rig clock)
  std::vector<std::string> stage;    // per row: "approach", "engage", "scoop", ... ("" when no ControllerState named it)
};

class DatasetExtractor {
 public:
  // Throws std::invalid_argument when max_pose_gap_s <= 0.
  explicit DatasetExtractor(ExtractOptions options = {});
  // One recorded message; `dds_topic` is the channel's dds_topic metadata
  // ("RockPose", ...). Other topics are ignored.
  void Add(std::string_view dds_topic, std::span<const uint8_t> cdr);
  ExtractResult Finish() const;

 private:
  struct State {
    int64_t stamp_ns;
    double x, z, theta;
    uint64_t active, completed, rejected;
  };
  struct Pose {
    int64_t segment;  // episodes begun before it (a reset keeps the rig clock: stamps repeat)
    int64_t stamp_ns;
    double x, z, theta;
    bool valid;
  };
  struct Command {
    int64_t segment;
    uint64_t id;
    double dx, dz, dtheta;
    int64_t episode;
    std::string rock_id;
    double rock_length_m;
  };
  ExtractOptions options_;
  ExtractCounts counts_;
  std::map<std::pair<int64_t, uint64_t>, std::string> stage_of_;  // (segment, command id) -> stage
  std::vector<State> states_;
  std::vector<Pose> poses_;
  std::vector<Command> commands_;
  rig::EpisodeTracker episodes_;
  int64_t episode_ = -1;
  int64_t segment_ = 0;
  std::string rock_id_;
  double rock_length_m_ = 0.0;
  double truth_length_m_ = 0.0;
};

// The *.mcap files of `dir` (not recursive), sorted by name. Throws
// std::invalid_argument when `dir` is not a directory.
std::vector<std::string> RecordingFiles(const std::string& dir);

// Reads every file (recording::McapReader; a file cut short by a crash is
// read up to its last complete record) and extracts. Throws
// recording::McapError for a file that is not MCAP.
ExtractResult ExtractDataset(const std::vector<std::string>& files, const ExtractOptions& options = {});

}  // namespace rockex::cli
