// One rig as the CLI drives it over DDS: `collect` (its own commands, step
// by step) and `campaign` (the controller's trials between resets) use it.
//
// The protocol it speaks (docs/architecture.md, "One control step"):
// - Connect: the arm driver (and any recorder) reads BucketCommand, rig_sim
//   answers SimReset, the arm driver has reported a BucketState.
// - Send(command) stamps it `issued_ns` = the newest BucketState's stamp
//   (the rig clock; the bucket is at rest between commands); Await(id)
//   returns once a BucketState names it completed or refused, or at the
//   timeout, or on SIGINT/SIGTERM.
// - Reset(spec): the SimReset rpc. rig_sim then publishes BEGIN, a truth,
//   the bucket's new pose and a frame, all stamped t_B; AwaitScene(episode)
//   waits until the BEGIN has begun that episode (rig/episode_tracker.h) and
//   both a BucketState and a rock pose stamped >= t_B have come (the three
//   streams interleave in any order).
// - BeginEpisode/EndEpisode write EpisodeEvent (rig_sim writes its own BEGIN
//   on a reset: only an operator's reset needs BeginEpisode).
// - Quiesce(episode): before a reset the rig must be at rest: END (which the
//   optimizer obeys), then STOP, CLEAR_FAULT if the arm holds after a fault,
//   until the arm has stayed idle for a settle window.
// Commands carry ids from `first_command_id` on, a range of the caller's
// own, so they never collide with the optimizer's in the estimator.
// Under DDS Security only some identities may write BucketCommand (the
// rig's optimizer and `collector`, common/security/policy.h): a session
// whose identity may not (a campaign as `operator`) has no command writer
// when options.commands is kIfPermitted; its Quiesce then ends the episode
// and waits for the arm to come to rest on its own (the optimizer obeys
// END, a move in flight ends within its duration), and an arm holding after
// a fault is an error naming the fix instead of a CLEAR_FAULT.
#pragma once

#include <chrono>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "dds/endpoint.h"
#include "dds/rpc_client.h"
#include "dds/types.h"
#include "rig/episode_tracker.h"

namespace rockex::cli {

// Whether the session needs its BucketCommand writer (see above).
enum class CommandAccess {
  kRequired,     // a refusal by DDS Security throws dds::SecurityError from the constructor
  kIfPermitted,  // a refusal leaves no writer: Send throws std::logic_error, Quiesce waits for rest
};

struct RigSessionOptions {
  std::string source = "cli";       // BucketCommand.source
  uint64_t first_command_id = 1;
  bool resets = true;               // a SimReset client (false: an operator resets the rig)
  bool watch_scene = false;         // read RockPose and BEGINs (AwaitScene, rock())
  int32_t event_history = 8;        // EpisodeEvents a late-joining reader is given (transient-local)
  CommandAccess commands = CommandAccess::kRequired;
};

enum class CommandResult { kCompleted, kRefused, kTimeout, kInterrupted };
const char* ToString(CommandResult r);

// What a reset asks rig_sim for; NaN: the scenario's default.
struct ResetSpec {
  uint32_t episode = 0;
  std::string soil = "flat";        // flat | disturbed
  std::string rock_id;
  uint64_t seed = 0;
  double rock_x_m = std::numeric_limits<double>::quiet_NaN();
};

// An EpisodeEvent's fields; stamp_ns 0 leaves it unstamped.
struct EpisodeMark {
  uint32_t episode = 0;
  int64_t stamp_ns = 0;
  std::string scenario, rock_id;
  double rock_length_m = 0.0;
  uint64_t seed = 0;
};

class RigSession {
 public:
  // Throws dds::Error when an entity cannot be created.
  RigSession(const dds::Participant& p, const std::string& rig, RigSessionOptions options = {});

  // Connect steps; each false on its timeout.
  bool WaitForCommandReaders(uint32_t n, std::chrono::nanoseconds timeout) const;
  bool WaitForEventReaders(uint32_t n, std::chrono::nanoseconds timeout) const;
  bool WaitForResetServer(std::chrono::nanoseconds timeout);
  bool WaitForState(std::chrono::nanoseconds timeout);

  // Takes what arrived (waiting up to `wait` for a BucketState); true when
  // a BucketState came.
  bool Poll(std::chrono::milliseconds wait);

  // Whether this session has a BucketCommand writer (always, unless
  // options.commands is kIfPermitted and the identity may not).
  bool can_command() const { return commands_.has_value(); }

  // Writes a command (see above); throws std::logic_error before the first
  // BucketState, or without a command writer.
  uint64_t Send(rockex_CommandKind kind, double dx_m, double dz_m, double dtheta_rad, double duration_s);
  // `reason`: the arm driver's, when refused.
  CommandResult Await(uint64_t command_id, std::chrono::nanoseconds timeout, std::string* reason = nullptr);

  // The SimReset rpc (requires options.resets).
  dds::RpcResult<rockex_SimResetReply> Reset(const ResetSpec& spec, std::chrono::nanoseconds timeout);
  // Requires watch_scene; false on timeout or shutdown.
  bool AwaitScene(uint32_t episode, std::chrono::nanoseconds timeout);
  // A scene that began at rig time t_ns without a BEGIN of rig_sim's (an
  // operator's reset): rock poses from t_ns on.
  void StartScene(int64_t t_ns);

  void BeginEpisode(const EpisodeMark& mark);
  void EndEpisode(const EpisodeMark& mark, const std::string& outcome);

  // END of `episode` ("aborted"), then the arm to rest (see above); false
  // and `why` after 20 s (without a command writer: at once when the arm
  // holds after a fault).
  bool Quiesce(uint32_t episode, std::string& why);

  // Waits (bounded) until every reader has acknowledged this session's
  // commands and events, e.g. before the process exits.
  void Flush(std::chrono::nanoseconds timeout);

  const std::optional<dds::Owned<rockex_BucketState>>& state() const { return state_; }
  // The rock where the current scene begins (watch_scene): the first valid
  // frame at or after the scene's start.
  const std::optional<dds::Owned<rockex_RockPose>>& rock() const { return rock_; }

 private:
  void Write(const EpisodeMark& mark, rockex_EpisodeEventKind kind, const std::string& outcome);

  RigSessionOptions options_;
  std::optional<dds::Writer<rockex_BucketCommand>> commands_;
  std::string identity_;  // the participant's DDS Security identity ("" plain)
  dds::Writer<rockex_EpisodeEvent> events_;
  dds::Reader<rockex_BucketState> states_;
  std::optional<dds::RpcClient<rockex_SimResetRequest, rockex_SimResetReply>> resets_;
  std::optional<dds::Reader<rockex_RockPose>> poses_;
  std::optional<dds::Reader<rockex_EpisodeEvent>> episodes_;
  uint64_t next_command_id_;
  std::optional<dds::Owned<rockex_BucketState>> state_;
  std::optional<dds::Owned<rockex_RockPose>> rock_;
  rig::EpisodeTracker episodes_seen_;  // the rig's EpisodeEvents (rig_sim's BEGINs, every END)
  int64_t scene_ns_ = std::numeric_limits<int64_t>::min();
};

}  // namespace rockex::cli
