// UrRtdeBackend (ur_rtde_backend.h).
#include "services/arm_driver/ur_rtde_backend.h"

#include <netdb.h>
#include <sys/socket.h>
#include <sys/time.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <thread>

#include "util/socket_fd.h"

namespace rockex::arm_driver {
namespace {

using Clock = std::chrono::steady_clock;

int64_t RealtimeNs() {
  timespec ts{};
  ::clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

std::string Fmt(const char* fmt, auto... args) {
  char buf[256];
  std::snprintf(buf, sizeof buf, fmt, args...);
  return buf;
}

void Replace(std::string& s, const std::string& key, const std::string& value) {
  for (std::size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size())) {
    s.replace(at, key.size(), value);
  }
}

std::string Num(double x) { return Fmt("%.9g", x); }

// Sends a URScript program to the secondary interface (it runs it at once).
void SendScript(const std::string& host, uint16_t port, const std::string& text) {
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* res = nullptr;
  if (::getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &res) != 0 || res == nullptr) {
    throw rtde::RtdeError("script port " + host + ":" + std::to_string(port) + ": cannot resolve host");
  }
  util::SocketFd fd(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  timeval tv{0, 500'000};
  ::setsockopt(fd.get(), SOL_SOCKET, SO_SNDTIMEO, &tv, sizeof tv);
  const int rc = fd.valid() ? ::connect(fd.get(), res->ai_addr, res->ai_addrlen) : -1;
  ::freeaddrinfo(res);
  if (rc != 0) {
    throw rtde::RtdeError("script port " + host + ":" + std::to_string(port) + ": connect: " + std::strerror(errno));
  }
  std::size_t sent = 0;
  while (sent < text.size()) {
    const ssize_t n = ::send(fd.get(), text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) throw rtde::RtdeError(std::string("script port: send: ") + std::strerror(errno));
    sent += static_cast<std::size_t>(n);
  }
  ::shutdown(fd.get(), SHUT_WR);
}

}  // namespace

const char* ToString(UrSafety s) {
  switch (s) {
    case UrSafety::kNormal: return "NORMAL";
    case UrSafety::kReduced: return "REDUCED";
    case UrSafety::kProtectiveStop: return "PROTECTIVE_STOP";
    case UrSafety::kRecovery: return "RECOVERY";
    case UrSafety::kSafeguardStop: return "SAFEGUARD_STOP";
    case UrSafety::kSystemEmergencyStop: return "SYSTEM_EMERGENCY_STOP";
    case UrSafety::kRobotEmergencyStop: return "ROBOT_EMERGENCY_STOP";
    case UrSafety::kViolation: return "VIOLATION";
    case UrSafety::kFault: return "FAULT";
    case UrSafety::kValidateJointId: return "VALIDATE_JOINT_ID";
    case UrSafety::kUndefined: return "UNDEFINED_SAFETY_MODE";
    case UrSafety::kAutomaticModeSafeguardStop: return "AUTOMATIC_MODE_SAFEGUARD_STOP";
    case UrSafety::kThreePositionEnablingStop: return "SYSTEM_THREE_POSITION_ENABLING_STOP";
  }
  return "UNKNOWN";
}

const char* ToString(UrRuntime s) {
  switch (s) {
    case UrRuntime::kStopping: return "STOPPING";
    case UrRuntime::kStopped: return "STOPPED";
    case UrRuntime::kPlaying: return "PLAYING";
    case UrRuntime::kPausing: return "PAUSING";
    case UrRuntime::kPaused: return "PAUSED";
    case UrRuntime::kResuming: return "RESUMING";
  }
  return "UNKNOWN";
}

std::string RenderProgram(const std::string& script_template, const UrConfig& c) {
  std::string s = script_template;
  Replace(s, "$REGISTER_OFFSET$", std::to_string(c.register_offset));
  Replace(s, "$WATCHDOG_CYCLES$", std::to_string(c.watchdog_cycles));
  Replace(s, "$SERVO_DT$", Num(1.0 / c.output_frequency_hz));
  Replace(s, "$LOOKAHEAD$", Num(c.servo_lookahead_s));
  Replace(s, "$GAIN$", Num(c.servo_gain));
  Replace(s, "$STOP_ACCEL$", Num(4.0));  // rad/s^2, joint space: a short, smooth stop
  const auto& t = c.tcp_offset;
  Replace(s, "$TCP_OFFSET$",
          "[" + Num(t[0]) + ", " + Num(t[1]) + ", " + Num(t[2]) + ", " + Num(t[3]) + ", " + Num(t[4]) + ", " + Num(t[5]) + "]");
  // Only comment lines may still mention a placeholder (the header documents them).
  std::size_t line_start = 0;
  while (line_start < s.size()) {
    const std::size_t end = std::min(s.find('\n', line_start), s.size());
    const std::string_view line(s.data() + line_start, end - line_start);
    const std::size_t first = line.find_first_not_of(" \t");
    const bool comment = first != std::string_view::npos && line[first] == '#';
    if (!comment) {
      const std::size_t a = line.find('$');
      if (a != std::string_view::npos) {
        throw std::invalid_argument("UR program: unfilled placeholder in line '" + std::string(line) + "'");
      }
    }
    line_start = end + 1;
  }
  return s;
}

std::vector<std::string> UrOutputRecipe(int reg) {
  return {"timestamp",       "actual_TCP_pose", "actual_q", "runtime_state", "safety_status",
          "output_int_register_" + std::to_string(reg), "output_int_register_" + std::to_string(reg + 1)};
}

std::vector<std::string> UrInputRecipe(int reg) {
  std::vector<std::string> in;
  for (int i = 0; i < 6; ++i) in.push_back("input_double_register_" + std::to_string(reg + i));
  in.push_back("input_int_register_" + std::to_string(reg));
  in.push_back("input_int_register_" + std::to_string(reg + 1));
  return in;
}

UrRtdeBackend::UrRtdeBackend(UrConfig config, std::string program)
    : config_(std::move(config)), program_(std::move(program)), frames_(config_) {}

UrRtdeBackend::~UrRtdeBackend() {
  if (client_) {
    try {
      WriteInputs(target_, 0);
      client_->Pause();
    } catch (const std::exception&) {
      // best effort at shutdown: the program's watchdog stops the arm anyway
    }
  }
}

std::vector<std::string> UrRtdeBackend::TakeEvents() {
  std::vector<std::string> out;
  out.swap(events_);
  return out;
}

void UrRtdeBackend::Latch(const std::string& reason) {
  if (!fault_.empty()) return;
  fault_ = reason;
  fault_reported_ = false;
  events_.push_back("fault: " + reason);
}

void UrRtdeBackend::ClearFault() {
  if (!fault_.empty()) events_.push_back("fault cleared: " + fault_);
  fault_.clear();
  fault_reported_ = true;
  settle_left_ = 0;
  if (client_) WriteInputs(target_, 0);  // mode 0 also unlatches the program's watchdog
  servo_mode_ = false;
  // A protective stop or an e-stop halts the program: restart it (when we run it).
  if (client_ && config_.send_program && last_runtime_ != UrRuntime::kPlaying) {
    try {
      SendScript(config_.host, config_.script_port, program_);
      events_.push_back("program sent again");
    } catch (const rtde::RtdeError& e) {
      Latch(std::string("cannot restart the program: ") + e.what());
    }
  }
}

void UrRtdeBackend::WriteInputs(const std::array<double, 6>& target, int32_t mode) {
  if (!client_) return;
  std::vector<rtde::Value> v;
  v.reserve(8);
  for (double x : target) v.push_back(rtde::Scalar(rtde::DataType::kDouble, x));
  v.push_back(rtde::Scalar(rtde::DataType::kInt32, ++counter_));
  v.push_back(rtde::Scalar(rtde::DataType::kInt32, mode));
  try {
    client_->Send(v);
    if (mode == 1) ++counters_.targets_written;
  } catch (const rtde::RtdeError& e) {
    Disconnect(e.what());
  }
}

void UrRtdeBackend::Disconnect(const std::string& why) {
  if (!client_) return;
  malformed_before_ += client_->malformed_packages();
  client_.reset();
  servo_mode_ = false;
  settle_left_ = 0;
  ++counters_.connection_losses;
  events_.push_back("connection lost: " + why);
  Latch("lost connection to the controller: " + why);
}

void UrRtdeBackend::TryConnect() {
  const auto now = Clock::now();
  if (last_attempt_ != Clock::time_point{} &&
      now - last_attempt_ < std::chrono::duration<double>(config_.reconnect_period_s)) {
    return;
  }
  last_attempt_ = now;
  try {
    rtde::ClientOptions o;
    o.host = config_.host;
    o.port = config_.rtde_port;
    o.output_frequency_hz = config_.output_frequency_hz;
    o.outputs = UrOutputRecipe(config_.register_offset);
    o.inputs = UrInputRecipe(config_.register_offset);
    o.timeout = std::chrono::milliseconds(500);
    auto c = std::make_unique<rtde::Client>(o);
    for (std::size_t i = 0; i < o.outputs.size(); ++i) idx_[i] = *c->output_recipe().Find(o.outputs[i]);
    const rtde::ControllerVersion v = c->controller_version();
    client_ = std::move(c);
    ++counters_.connects;
    WriteInputs(target_, 0);  // hold before the program starts
    if (client_ && config_.send_program) SendScript(config_.host, config_.script_port, program_);
    last_package_ = Clock::now();
    events_.push_back(Fmt("connected to %s:%u, controller %u.%u.%u.%u, RTDE protocol 2 at %g Hz%s", config_.host.c_str(),
                          config_.rtde_port, v.major, v.minor, v.bugfix, v.build, config_.output_frequency_hz,
                          config_.send_program ? ", program sent" : ", program from the pendant"));
    last_connect_error_.clear();
    ever_connected_ = true;
  } catch (const std::exception& e) {
    client_.reset();
    if (last_connect_error_ != e.what()) events_.push_back(std::string("cannot connect: ") + e.what());
    last_connect_error_ = e.what();
  }
}

std::optional<UrRtdeBackend::Sample> UrRtdeBackend::Evaluate(const std::vector<rtde::Value>& values) {
  Sample s;
  const double ts = values[idx_[0]].scalar();
  std::array<double, 6> tcp{};
  bool finite = std::isfinite(ts);
  for (int i = 0; i < 6; ++i) {
    tcp[i] = values[idx_[1]].v[i];
    finite = finite && std::isfinite(tcp[i]) && std::isfinite(values[idx_[2]].v[i]);
  }
  if (!finite) {
    ++nonfinite_packages_;
    ++counters_.malformed_packages;
    return std::nullopt;
  }
  const PlanarProjection pr = frames_.ToPlane(tcp);
  s.pose = pr.pose;
  s.stamp_ns = clock_.ToRig(std::llround(ts * 1e9), RealtimeNs());
  const auto safety = static_cast<UrSafety>(static_cast<int32_t>(values[idx_[4]].scalar()));
  const auto runtime = static_cast<UrRuntime>(static_cast<uint32_t>(values[idx_[3]].scalar()));
  const auto status = static_cast<UrProgramStatus>(static_cast<int32_t>(values[idx_[5]].scalar()));
  last_runtime_ = runtime;
  if (safety != UrSafety::kNormal && safety != UrSafety::kReduced) {
    s.condition = std::string("safety status ") + ToString(safety);
  } else if (servo_mode_ && runtime != UrRuntime::kPlaying) {
    s.condition = std::string("the servo program is not running (runtime_state ") + ToString(runtime) + ")";
  } else if (status == UrProgramStatus::kWatchdogExpired) {
    s.condition = Fmt("watchdog expired on the controller: no new target for %d cycles", config_.watchdog_cycles);
  } else if (status == UrProgramStatus::kUnreachable) {
    s.condition = "target unreachable (no inverse kinematics solution)";
  } else if (pr.off_plane_m > config_.plane_tolerance_m || pr.off_plane_rad > config_.plane_tolerance_rad) {
    s.condition = Fmt("bucket off the x-z plane by %.4f m, %.4f rad (tolerance %.4f m, %.4f rad)", pr.off_plane_m,
                      pr.off_plane_rad, config_.plane_tolerance_m, config_.plane_tolerance_rad);
  }
  return s;
}

ArmFeedback UrRtdeBackend::Make(uint64_t seq, const Sample& s) const {
  return ArmFeedback{seq, s.stamp_ns, s.pose, !fault_.empty(), fault_};
}

void UrRtdeBackend::Send(const ArmSetpoint& sp) {
  if (sp.seq == 0) {
    query_pending_ = true;
    return;
  }
  outstanding_ = sp.seq;
  settle_left_ = 0;
  if (!client_) return;
  auto hold = [&] {
    if (servo_mode_) WriteInputs(target_, 0);
    servo_mode_ = false;
  };
  if (!fault_.empty()) return hold();
  const ArmPose& p = sp.pose;
  if (!std::isfinite(p.x_m) || !std::isfinite(p.z_m) || !std::isfinite(p.theta_rad) ||
      !config_.workspace.Contains(p)) {
    ++counters_.refused_targets;
    Latch(Fmt("target (%.4f m, %.4f m, %.4f rad) outside the workspace: not sent", p.x_m, p.z_m, p.theta_rad));
    return hold();
  }
  target_ = frames_.ToBase(p);
  WriteInputs(target_, 1);
  servo_mode_ = client_ != nullptr;
  // After a move's last setpoint the program keeps tracking it for twice its
  // lookahead time (servoj lags by about that), then holds.
  if (sp.last) settle_left_ = static_cast<int>(std::ceil(2.0 * config_.servo_lookahead_s * config_.output_frequency_hz)) + 1;
}

std::vector<ArmFeedback> UrRtdeBackend::Receive(std::chrono::nanoseconds timeout) {
  std::vector<ArmFeedback> out;
  auto report_fault = [&] {
    if (!last_) return;
    if (outstanding_) {
      out.push_back(Make(*outstanding_, *last_));
      outstanding_.reset();
      fault_reported_ = true;
    } else if (!fault_reported_) {
      out.push_back(Make(0, *last_));
      fault_reported_ = true;
    }
  };
  if (!client_) TryConnect();
  if (!client_) {
    if (ever_connected_ && fault_.empty()) Latch("not connected to the controller: " + last_connect_error_);
    report_fault();
    if (out.empty()) std::this_thread::sleep_for(std::min<std::chrono::nanoseconds>(timeout, std::chrono::milliseconds(20)));
    return out;
  }
  std::vector<std::vector<rtde::Value>> packages;
  try {
    packages = client_->Receive(timeout);
    counters_.malformed_packages = malformed_before_ + client_->malformed_packages() + nonfinite_packages_;
  } catch (const rtde::RtdeError& e) {
    Disconnect(e.what());
    report_fault();
    return out;
  }
  const auto now = Clock::now();
  if (packages.empty()) {
    if (now - last_package_ > std::chrono::duration<double>(config_.lost_connection_s)) {
      Disconnect(Fmt("no data package for %.3f s", std::chrono::duration<double>(now - last_package_).count()));
      report_fault();
    }
    return out;
  }
  last_package_ = now;
  counters_.data_packages += packages.size();
  std::optional<Sample> newest;
  for (const auto& p : packages) {
    auto s = Evaluate(p);
    if (!s) continue;
    if (!s->condition.empty()) Latch(s->condition);
    newest = std::move(s);
  }
  if (!newest) return out;
  last_ = newest;
  if (!fault_.empty()) {
    if (servo_mode_) WriteInputs(target_, 0);
    servo_mode_ = false;
    settle_left_ = 0;
  } else if (settle_left_ > 0 && !outstanding_) {
    settle_left_ -= static_cast<int>(packages.size());
    if (settle_left_ > 0) {
      WriteInputs(target_, 1);
    } else {
      WriteInputs(target_, 0);
      servo_mode_ = false;
    }
  }
  if (outstanding_) {
    out.push_back(Make(*outstanding_, *last_));
    outstanding_.reset();
    if (!fault_.empty()) fault_reported_ = true;
    last_reported_ = last_->pose;
    return out;
  }
  const bool moved = std::abs(last_->pose.x_m - last_reported_.x_m) > 1e-3 ||
                     std::abs(last_->pose.z_m - last_reported_.z_m) > 1e-3 ||
                     std::abs(last_->pose.theta_rad - last_reported_.theta_rad) > 1e-3;
  if (query_pending_ || !fault_reported_ ||
      (moved && settle_left_ <= 0 && now - last_idle_report_ > std::chrono::milliseconds(100))) {
    out.push_back(Make(0, *last_));
    query_pending_ = false;
    fault_reported_ = true;
    last_reported_ = last_->pose;
    last_idle_report_ = now;
  }
  return out;
}

}  // namespace rockex::arm_driver
