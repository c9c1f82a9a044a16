// The simulated OptiTrack: which rig times get a NatNet frame of the rock,
// and what Motive would have streamed at those times (seeded noise,
// dropouts, the mocap-to-world calibration). No sockets, no DDS.
//
// Timing rule (lock-step: frames come out as the physics passes the times,
// so faster than real time when the physics is). Mocap boundaries are the
// times k / rate_hz after the episode's start (the rig time given to
// Restart), k integer. After a servo step that ended at rig time t (ns), a
// frame is produced when the step crossed at least one boundary, i.e.
// floor((t - t0) * rate) > floor((t_prev - t0) * rate) with t_prev the end of
// the previous step (a boundary within 0.5 ns after t counts as crossed). The
// frame is the pose AT t, stamped t: the physics has no pose at the boundary
// itself, and the estimator wants "the rock pose stamped at the end of the
// step". So with 125 Hz servo and 120 Hz mocap, 24 of every 25 steps carry a
// frame, among them every step ending a whole 1/120 s after the start (e.g.
// every whole second, where 1 s commands end); when the servo period is
// longer than the mocap period the frame rate is the servo rate. Flush() adds
// a frame at t unless one was already produced at t (after a command's last
// setpoint, so the end of every command has a frame stamped at its end). A
// reset always produces a frame, and so does every idle repeat (Force).
//
// Noise and dropouts are a pure function of (seed, key, t - t0), the key
// given to Restart (rig_sim passes the scenario's seed): x, z,
// theta get independent N(0, noise^2) and the body is "not tracked" (params
// bit cleared, pose still the noisy one) with probability dropout_prob. So
// an episode's stream is the same whatever the wall-clock timing of the idle
// flushes, whatever rig time it starts at and whatever its number: the rig
// clock runs on across resets and episode numbers are the campaign's, and an
// episode must not depend on the ones before it (the trials of a parallel
// campaign run after different predecessors; `rockex learn` numbers a
// round's trials after the last round's).
#pragma once

#include <cstdint>
#include <optional>

#include "natnet/calibration.h"
#include "natnet/frame.h"
#include "sim/pose2.h"

namespace rockex::rig_sim {

struct MocapConfig {
  double rate_hz = 120.0;       // of rig time; 0 < rate_hz <= 10000
  int32_t body_id = 1;          // the rock's NatNet streaming id
  double noise_m = 0.0;         // std dev of x and z noise (m), >= 0
  double noise_rad = 0.0;       // std dev of theta noise (rad), >= 0
  double dropout_prob = 0.0;    // per frame, [0, 1]
  uint64_t seed = 1;
  natnet::Calibration calibration = natnet::Calibration::MotiveYUp();  // world <- mocap
};

struct MocapCounters {
  uint64_t frames = 0;
  uint64_t dropouts = 0;
};

class MocapStream {
 public:
  // Throws std::invalid_argument for a field outside its range above.
  explicit MocapStream(MocapConfig config);

  // Restarts the boundary bookkeeping at rig time now_ns (start, reset: the
  // episode's t0) and sets the key that seeds the noise (the scenario's
  // seed). Frame numbers keep increasing (the bridge drops frames whose
  // number does not increase).
  void Restart(int64_t now_ns, uint64_t noise_key);

  // After a step that ended at now_ns with the rock at `rock` (world): the
  // frame when the step crossed a mocap boundary (rule above), else nullopt.
  std::optional<natnet::Frame> AfterStep(int64_t now_ns, const sim::Pose2& rock);

  // A frame at now_ns unless one was already produced at now_ns.
  std::optional<natnet::Frame> Flush(int64_t now_ns, const sim::Pose2& rock);
  // A frame at now_ns in any case (a reset: the scene changed at the same
  // rig time, so a second frame with that stamp carries the new rock).
  natnet::Frame Force(int64_t now_ns, const sim::Pose2& rock) { return Make(now_ns, rock); }

  // The boundary index floor((t - t0) * rate_hz) of rig time t_ns (0.5 ns tolerance).
  int64_t BoundaryIndex(int64_t t_ns) const;

  const MocapConfig& config() const { return config_; }
  const MocapCounters& counters() const { return counters_; }
  // Rig time of the last frame produced (-1 before any).
  int64_t last_frame_ns() const { return last_frame_ns_; }

 private:
  natnet::Frame Make(int64_t now_ns, const sim::Pose2& rock);

  MocapConfig config_;
  MocapCounters counters_;
  uint64_t noise_key_ = 0;
  uint32_t next_frame_number_ = 1;
  int64_t origin_ns_ = 0;  // t0: the rig time of the last Restart
  int64_t last_boundary_ = 0;
  int64_t last_frame_ns_ = -1;
};

}  // namespace rockex::rig_sim
