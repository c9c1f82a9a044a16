#include "cli/rig_session.h"

#include <spdlog/spdlog.h>

#include <stdexcept>
#include <thread>

#include "dds/error.h"
#include "dds/json.h"
#include "dds/rig_convert.h"
#include "dds/waitset.h"

namespace rockex::cli {
namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;
}  // namespace

const char* ToString(CommandResult r) {
  switch (r) {
    case CommandResult::kCompleted: return "completed";
    case CommandResult::kRefused: return "refused";
    case CommandResult::kTimeout: return "timed out";
    case CommandResult::kInterrupted: return "interrupted";
  }
  return "?";
}

RigSession::RigSession(const dds::Participant& p, const std::string& rig, RigSessionOptions options)
    : options_(std::move(options)),
      identity_(p.identity()),
      events_(p, dds::RigPartition(rig), dds::profile::Status(options_.event_history)),
      states_(p, dds::RigPartition(rig), dds::profile::Sensor(256)),
      next_command_id_(options_.first_command_id) {
  const std::string partition = dds::RigPartition(rig);
  try {
    commands_.emplace(p, partition, dds::profile::Command());
  } catch (const dds::SecurityError&) {
    if (options_.commands == CommandAccess::kRequired) throw;
    spdlog::info("DDS Security: identity {} may not write BucketCommand in {}: ending episodes without STOP or "
                 "CLEAR_FAULT (the arm comes to rest on its own)",
                 identity_, partition);
  }
  if (options_.resets) resets_.emplace(p, partition);
  if (options_.watch_scene) {
    poses_.emplace(p, partition, dds::profile::Sensor(256));
    episodes_.emplace(p, partition, dds::profile::Status(16));
  }
}

bool RigSession::WaitForCommandReaders(uint32_t n, std::chrono::nanoseconds timeout) const {
  if (!commands_) throw std::logic_error("RigSession: no BucketCommand writer (identity " + identity_ + ")");
  return commands_->WaitForReaders(n, timeout);
}

bool RigSession::WaitForEventReaders(uint32_t n, std::chrono::nanoseconds timeout) const {
  return events_.WaitForReaders(n, timeout);
}

bool RigSession::WaitForResetServer(std::chrono::nanoseconds timeout) {
  if (!resets_) throw std::logic_error("RigSession: no reset client (options.resets is false)");
  return resets_->WaitForServer(timeout);
}

bool RigSession::WaitForState(std::chrono::nanoseconds timeout) {
  const auto until = Clock::now() + timeout;
  while (!state_ && Clock::now() < until && !dds::Shutdown::Requested()) Poll(200ms);
  return state_.has_value();
}

bool RigSession::Poll(std::chrono::milliseconds wait) {
  states_.WaitForData(wait);
  bool got = false;
  for (auto& s : states_.TakeValid(256)) {
    state_ = std::move(s);
    got = true;
  }
  if (poses_) {
    for (auto& r : poses_->TakeValid(256)) {
      // The first valid frame at or after the scene's start (a reset's frame
      // and its repeats share one stamp and pose): the rock where the
      // episode begins, whatever arrives after it.
      if (r->tracking_valid && r->stamp_ns >= scene_ns_ && (!rock_ || (*rock_)->stamp_ns < scene_ns_)) {
        rock_ = std::move(r);
      }
    }
  }
  if (episodes_) {
    for (auto& e : episodes_->TakeValid(16)) {
      std::string why;
      if (const auto event = dds::FromDds(*e, why)) episodes_seen_.OnEvent(*event);
    }
  }
  return got;
}

uint64_t RigSession::Send(rockex_CommandKind kind, double dx_m, double dz_m, double dtheta_rad, double duration_s) {
  if (!commands_) throw std::logic_error("RigSession::Send: no BucketCommand writer (identity " + identity_ + ")");
  if (!state_) throw std::logic_error("RigSession::Send before the first BucketState");
  dds::Owned<rockex_BucketCommand> cmd;
  cmd->command_id = next_command_id_++;
  cmd->kind = kind;
  cmd->dx_m = dx_m;
  cmd->dz_m = dz_m;
  cmd->dtheta_rad = dtheta_rad;
  cmd->duration_s = duration_s;
  cmd->issued_ns = (*state_)->stamp_ns;
  dds::CopyString(cmd->source, options_.source);
  commands_->Write(*cmd);
  return cmd->command_id;
}

CommandResult RigSession::Await(uint64_t command_id, std::chrono::nanoseconds timeout, std::string* reason) {
  const auto deadline = Clock::now() + timeout;
  while (Clock::now() < deadline) {
    if (dds::Shutdown::Requested()) return CommandResult::kInterrupted;
    Poll(100ms);
    if (!state_) continue;
    const auto& s = *state_;
    if (s->last_completed_command_id == command_id) return CommandResult::kCompleted;
    if (s->last_rejected_command_id == command_id) {
      if (reason) *reason = s->reason;
      return CommandResult::kRefused;
    }
  }
  return CommandResult::kTimeout;
}

dds::RpcResult<rockex_SimResetReply> RigSession::Reset(const ResetSpec& spec, std::chrono::nanoseconds timeout) {
  if (!resets_) throw std::logic_error("RigSession: no reset client (options.resets is false)");
  dds::Owned<rockex_SimResetRequest> q;
  q->episode = spec.episode;
  q->soil = spec.soil == "disturbed" ? rockex_SOIL_DISTURBED : rockex_SOIL_FLAT;
  dds::CopyString(q->rock_id, spec.rock_id);
  q->seed = spec.seed;
  q->rock_x_m = spec.rock_x_m;
  q->bucket_x_m = q->bucket_z_m = q->bucket_theta_rad = std::numeric_limits<double>::quiet_NaN();
  return resets_->Call(*q, timeout);
}

bool RigSession::AwaitScene(uint32_t episode, std::chrono::nanoseconds timeout) {
  if (!episodes_) throw std::logic_error("RigSession::AwaitScene without watch_scene");
  const auto until = Clock::now() + timeout;
  while (Clock::now() < until && !dds::Shutdown::Requested()) {
    Poll(50ms);
    if (!episodes_seen_.has_episode() || episodes_seen_.episode() != episode) continue;
    scene_ns_ = episodes_seen_.begin_stamp_ns();
    if (rock_ && (*rock_)->stamp_ns < scene_ns_) rock_.reset();
    if (state_ && (*state_)->stamp_ns >= scene_ns_ && rock_) return true;
  }
  return false;
}

void RigSession::StartScene(int64_t t_ns) {
  scene_ns_ = t_ns;
  if (rock_ && (*rock_)->stamp_ns < scene_ns_) rock_.reset();
}

void RigSession::Write(const EpisodeMark& mark, rockex_EpisodeEventKind kind, const std::string& outcome) {
  dds::Owned<rockex_EpisodeEvent> ev;
  ev->episode = mark.episode;
  ev->kind = kind;
  ev->stamp_ns = mark.stamp_ns;
  dds::CopyString(ev->scenario, mark.scenario);
  dds::CopyString(ev->rock_id, mark.rock_id);
  ev->rock_length_m = mark.rock_length_m;
  ev->seed = mark.seed;
  dds::CopyString(ev->outcome, outcome);
  events_.Write(*ev);
}

void RigSession::BeginEpisode(const EpisodeMark& mark) { Write(mark, rockex_EPISODE_BEGIN, ""); }

void RigSession::EndEpisode(const EpisodeMark& mark, const std::string& outcome) {
  Write(mark, rockex_EPISODE_END, outcome);
}

bool RigSession::Quiesce(uint32_t episode, std::string& why) {
  EpisodeMark end;
  end.episode = episode;
  EndEpisode(end, "aborted");
  const auto deadline = Clock::now() + 20s;
  // Only this call's BucketStates count: the arm's mode now, not before.
  state_.reset();
  auto send = [&](rockex_CommandKind kind) { Send(kind, 0.0, 0.0, 0.0, 0.0); };
  // The optimizer's last decision may be in flight when END goes out; a
  // little time for it to see END before the arm is stopped (a move that
  // still lands after the STOP is caught by the settle window below).
  std::this_thread::sleep_for(100ms);
  // At rest means idle for a settle window: a move the optimizer decided
  // before END reached it can still land after our STOP (under load, or at
  // start-up while discovery settles); it is stopped again.
  constexpr auto kSettle = 300ms;
  // Without a command writer nothing is sent: idle for the settle window is
  // at rest, holding after a fault is for someone who may clear it.
  bool stop_sent = !commands_, clear_sent = false;
  bool idle = false;
  auto idle_since = Clock::now();
  while (Clock::now() < deadline) {
    Poll(50ms);
    if (!state_) continue;
    const rockex_BucketMode mode = (*state_)->mode;
    const auto now = Clock::now();
    if (mode == rockex_BUCKET_IDLE && stop_sent) {
      if (!idle) idle_since = now;
      idle = true;
      if (now - idle_since >= kSettle) return true;
      continue;
    }
    if (idle) {  // moving again after it was stopped
      idle = false;
      stop_sent = !commands_;
      clear_sent = false;
    }
    if (!commands_) {
      if (mode == rockex_BUCKET_HOLDING) {
        why = "the arm holds after a fault (" + std::string((*state_)->reason) + ") and identity " + identity_ +
              " may not send CLEAR_FAULT; fix: clear it as an identity that may command the arm (e.g. "
              "ROCKEX_IDENTITY=collector)";
        return false;
      }
      continue;
    }
    if (!stop_sent) {
      send(rockex_COMMAND_STOP);
      stop_sent = true;
    } else if (mode == rockex_BUCKET_HOLDING && !clear_sent) {
      send(rockex_COMMAND_CLEAR_FAULT);
      clear_sent = true;
    }
  }
  why = state_ ? std::string("arm did not come to rest (mode ") + dds::ToString((*state_)->mode) + ")"
               : "no BucketState from the arm";
  return false;
}

void RigSession::Flush(std::chrono::nanoseconds timeout) {
  const auto t = static_cast<dds_duration_t>(timeout.count());
  if (commands_) dds_wait_for_acks(commands_->get(), t);
  dds_wait_for_acks(events_.get(), t);
}

}  // namespace rockex::cli
