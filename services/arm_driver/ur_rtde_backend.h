// The Universal Robots backend: the arm over RTDE (rtde/client.h) with the
// servo program ur/rockex_servo.script running on the controller (its
// register contract is in that file). UrRtdeBackend is lock-step from the
// driver's side (arm_backend.h), the controller's data packages being the
// clock: setpoint k is written to the input registers, and the next output
// data package (one per servo period at output_frequency_hz = --servo-hz)
// answers it as feedback k with the measured pose (actual_TCP_pose projected
// on the bucket plane, ur_config.h) stamped with the controller's
// `timestamp` put on the rig clock (rig/source_clock.h).
//
// Faults. Each of these latches a fault with a one-line reason, stops
// servoing (the program is told mode 0: hold, or never got the target) and
// is reported in every feedback until ClearFault() is called (the driver's
// CLEAR_FAULT; with send_program it also restarts a program that a stop
// halted) and the condition is gone:
//  - safety_status not NORMAL/REDUCED: protective stop, safeguard stop,
//    system/robot emergency stop, violation, fault, ...;
//  - runtime_state not PLAYING (the program is not running);
//  - the program's status register: watchdog expired, target unreachable;
//  - the pose off the bucket plane by more than the config's tolerances;
//  - a target outside the config's workspace or not finite: not written at
//    all (no target outside the workspace ever reaches the controller);
//  - the connection lost (closed, framing lost, or no data package for
//    lost_connection_s): reconnects every reconnect_period_s, without a
//    restart; the fault stays latched until cleared.
// A malformed data package (wrong size or recipe) is skipped and counted;
// the next good one answers the setpoint.
//
// While idle, the backend reports the pose (feedback seq 0) on a pose query,
// when a fault latches, and when the arm moved (e.g. freedrive) by more than
// 1 mm or 1 mrad, at most every 100 ms.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "rig/source_clock.h"
#include "rtde/client.h"
#include "services/arm_driver/arm_backend.h"
#include "services/arm_driver/ur_config.h"

namespace rockex::arm_driver {

// safety_status (RTDE, e-Series; = safety_mode on CB3).
enum class UrSafety : int32_t {
  kNormal = 1, kReduced = 2, kProtectiveStop = 3, kRecovery = 4, kSafeguardStop = 5,
  kSystemEmergencyStop = 6, kRobotEmergencyStop = 7, kViolation = 8, kFault = 9,
  kValidateJointId = 10, kUndefined = 11, kAutomaticModeSafeguardStop = 12, kThreePositionEnablingStop = 13,
};
// runtime_state (RTDE).
enum class UrRuntime : uint32_t { kStopping = 0, kStopped = 1, kPlaying = 2, kPausing = 3, kPaused = 4, kResuming = 5 };
// The program's status register (ur/rockex_servo.script).
enum class UrProgramStatus : int32_t { kNotRunning = 0, kHolding = 1, kServoing = 2, kWatchdogExpired = 3, kUnreachable = 4 };
const char* ToString(UrSafety s);
const char* ToString(UrRuntime s);

// The program text with the placeholders filled in from the config. Throws
// std::invalid_argument if a $NAME$ placeholder is left unfilled.
std::string RenderProgram(const std::string& script_template, const UrConfig& config);

// The RTDE recipes the backend uses (for the fake controller in the tests and the docs).
std::vector<std::string> UrOutputRecipe(int register_offset);
std::vector<std::string> UrInputRecipe(int register_offset);

struct UrCounters {
  uint64_t connects = 0;
  uint64_t connection_losses = 0;
  uint64_t data_packages = 0;
  uint64_t malformed_packages = 0;  // skipped: wrong size or recipe, unknown type, non-finite pose
  uint64_t refused_targets = 0;   // outside the workspace or not finite: never written
  uint64_t targets_written = 0;
};

class UrRtdeBackend : public ArmBackend {
 public:
  // `program` is the rendered program text (RenderProgram); sent on every
  // connect when config.send_program. Does not connect yet (Receive does).
  UrRtdeBackend(UrConfig config, std::string program);
  ~UrRtdeBackend() override;

  std::string name() const override { return "ur-rtde"; }
  bool lock_step() const override { return true; }
  void Send(const ArmSetpoint& setpoint) override;
  std::vector<ArmFeedback> Receive(std::chrono::nanoseconds timeout) override;
  bool connected() const override { return client_ != nullptr; }
  void ClearFault() override;

  const UrCounters& counters() const { return counters_; }
  // The latched fault ("" when none).
  const std::string& fault() const { return fault_; }
  std::vector<std::string> TakeEvents() override;

 private:
  struct Sample {
    int64_t stamp_ns = 0;
    ArmPose pose;
    std::string condition;  // a fault condition in this package, "" when none
  };
  void TryConnect();
  void Disconnect(const std::string& why);
  void Latch(const std::string& reason);
  void WriteInputs(const std::array<double, 6>& target, int32_t mode);
  std::optional<Sample> Evaluate(const std::vector<rtde::Value>& values);
  ArmFeedback Make(uint64_t seq, const Sample& s) const;

  UrConfig config_;
  std::string program_;
  UrFrames frames_;
  std::unique_ptr<rtde::Client> client_;
  std::chrono::steady_clock::time_point last_attempt_{};
  std::chrono::steady_clock::time_point last_package_{};
  std::chrono::steady_clock::time_point last_idle_report_{};
  rig::SourceClock clock_;
  std::string fault_;
  bool fault_reported_ = true;
  std::optional<uint64_t> outstanding_;
  bool query_pending_ = false;
  int32_t counter_ = 0;
  std::array<double, 6> target_{};
  bool have_target_ = false;
  int settle_left_ = 0;    // after a move's last setpoint: keep servoing to it this many packages, then hold
  bool servo_mode_ = false;
  std::optional<Sample> last_;
  ArmPose last_reported_;
  std::string last_connect_error_;
  bool ever_connected_ = false;
  UrRuntime last_runtime_ = UrRuntime::kStopped;
  std::vector<std::string> events_;
  UrCounters counters_;
  uint64_t malformed_before_ = 0;    // in connections before this one
  uint64_t nonfinite_packages_ = 0;  // well-formed, but a non-finite pose or time
  std::size_t idx_[7] = {};  // recipe indices: timestamp, tcp, q, runtime, safety, status, echo
};

}  // namespace rockex::arm_driver
