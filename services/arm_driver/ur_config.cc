// UrConfig parsing and the UR frame maths (ur_config.h).
#include "services/arm_driver/ur_config.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace rockex::arm_driver {
namespace {

using nlohmann::json;

[[noreturn]] void Bad(const std::string& key, const std::string& why) {
  throw std::invalid_argument("UR config: " + key + ": " + why);
}

const json& Required(const json& j, const std::string& key) {
  if (!j.contains(key)) Bad(key, "missing");
  return j.at(key);
}

double Number(const json& j, const std::string& key) {
  const json& v = Required(j, key);
  if (!v.is_number()) Bad(key, "not a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) Bad(key, "not finite");
  return x;
}
double Positive(const json& j, const std::string& key) {
  const double x = Number(j, key);
  if (!(x > 0.0)) Bad(key, "must be > 0");
  return x;
}
int Integer(const json& j, const std::string& key, int lo, int hi) {
  const json& v = Required(j, key);
  if (!v.is_number_integer()) Bad(key, "not an integer");
  const int64_t x = v.get<int64_t>();
  if (x < lo || x > hi) Bad(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return static_cast<int>(x);
}
template <std::size_t N>
std::array<double, N> Numbers(const json& j, const std::string& key) {
  const json& v = Required(j, key);
  if (!v.is_array() || v.size() != N) Bad(key, "must be an array of " + std::to_string(N) + " numbers");
  std::array<double, N> out{};
  for (std::size_t i = 0; i < N; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>())) Bad(key, "element " + std::to_string(i) + " is not a finite number");
    out[i] = v[i].get<double>();
  }
  return out;
}
std::pair<double, double> Range(const json& j, const std::string& parent, const std::string& key) {
  if (!j.is_object()) Bad(parent, "must be an object");
  std::array<double, 2> r{};
  try {
    r = Numbers<2>(j, key);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string(e.what()).replace(0, std::string("UR config: ").size(), "UR config: " + parent + "."));
  }
  if (!(r[0] < r[1])) Bad(parent + "." + key, "min must be < max");
  return {r[0], r[1]};
}

Eigen::Vector3d V3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

}  // namespace

Eigen::Matrix3d FromRotationVector(const Eigen::Vector3d& rv) {
  const double angle = rv.norm();
  if (angle < 1e-15) return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix();
}

Eigen::Vector3d ToRotationVector(const Eigen::Matrix3d& r) {
  const Eigen::AngleAxisd aa(r);
  return aa.axis() * aa.angle();
}

UrConfig ParseUrConfig(std::string_view json_text, const std::string& base_dir) {
  json j;
  try {
    j = json::parse(json_text);
  } catch (const json::exception& e) {
    throw std::invalid_argument(std::string("UR config: not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw std::invalid_argument("UR config: not a JSON object");
  static const char* kKeys[] = {"host", "rtde_port", "script_port", "send_program", "program", "output_frequency_hz",
                                "register_offset", "watchdog_cycles", "lost_connection_s", "reconnect_period_s",
                                "world_in_base", "tcp_offset", "tool_rotation_at_zero", "plane_tolerance_m",
                                "plane_tolerance_rad", "workspace", "max_tcp_speed_mps", "max_tcp_accel_mps2", "servo"};
  for (const auto& [key, _] : j.items()) {
    if (std::find_if(std::begin(kKeys), std::end(kKeys), [&](const char* k) { return key == k; }) == std::end(kKeys)) {
      Bad(key, "unknown key");
    }
  }
  UrConfig c;
  const json& host = Required(j, "host");
  if (!host.is_string() || host.get<std::string>().empty()) Bad("host", "must be a non-empty string");
  c.host = host.get<std::string>();
  if (j.contains("rtde_port")) c.rtde_port = static_cast<uint16_t>(Integer(j, "rtde_port", 1, 65535));
  if (j.contains("script_port")) c.script_port = static_cast<uint16_t>(Integer(j, "script_port", 1, 65535));
  const json& send = Required(j, "send_program");
  if (!send.is_boolean()) Bad("send_program", "must be true or false");
  c.send_program = send.get<bool>();
  const json& program = Required(j, "program");
  if (!program.is_string() || program.get<std::string>().empty()) Bad("program", "must be a file name");
  std::filesystem::path pp(program.get<std::string>());
  c.program_path = (pp.is_absolute() ? pp : std::filesystem::path(base_dir) / pp).string();
  c.output_frequency_hz = Positive(j, "output_frequency_hz");
  if (c.output_frequency_hz > 500.0) Bad("output_frequency_hz", "must be <= 500 (the e-Series control rate)");
  c.register_offset = Integer(j, "register_offset", 0, 42);
  c.watchdog_cycles = Integer(j, "watchdog_cycles", 2, 100000);
  c.lost_connection_s = Positive(j, "lost_connection_s");
  c.reconnect_period_s = Positive(j, "reconnect_period_s");

  const json& wib = Required(j, "world_in_base");
  if (!wib.is_object()) Bad("world_in_base", "must be an object");
  const Eigen::Vector3d p = V3(Numbers<3>(wib, "position_m"));
  const Eigen::Vector3d rv = V3(Numbers<3>(wib, "rotation_vector"));
  c.base_from_world = Eigen::Isometry3d::Identity();
  c.base_from_world.linear() = FromRotationVector(rv);
  c.base_from_world.translation() = p;
  c.tcp_offset = Numbers<6>(j, "tcp_offset");
  if (Eigen::Vector3d(c.tcp_offset[0], c.tcp_offset[1], c.tcp_offset[2]).norm() > 1.0) {
    Bad("tcp_offset", "longer than 1 m (units are metres)");
  }
  c.tool_rotation_at_zero = FromRotationVector(V3(Numbers<3>(j, "tool_rotation_at_zero")));
  c.plane_tolerance_m = Positive(j, "plane_tolerance_m");
  c.plane_tolerance_rad = Positive(j, "plane_tolerance_rad");
  const json& ws = Required(j, "workspace");
  std::tie(c.workspace.x_min_m, c.workspace.x_max_m) = Range(ws, "workspace", "x_m");
  std::tie(c.workspace.z_min_m, c.workspace.z_max_m) = Range(ws, "workspace", "z_m");
  std::tie(c.workspace.theta_min_rad, c.workspace.theta_max_rad) = Range(ws, "workspace", "theta_rad");
  c.max_tcp_speed_mps = Positive(j, "max_tcp_speed_mps");
  c.max_tcp_accel_mps2 = Positive(j, "max_tcp_accel_mps2");
  if (j.contains("servo")) {
    const json& s = j.at("servo");
    c.servo_lookahead_s = Number(s, "lookahead_time_s");
    if (c.servo_lookahead_s < 0.03 || c.servo_lookahead_s > 0.2) Bad("servo.lookahead_time_s", "must be in [0.03, 0.2] (servoj)");
    c.servo_gain = Number(s, "gain");
    if (c.servo_gain < 100 || c.servo_gain > 2000) Bad("servo.gain", "must be in [100, 2000] (servoj)");
  }
  return c;
}

UrConfig LoadUrConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("UR config: cannot read " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  return ParseUrConfig(ss.str(), dir.empty() ? "." : dir.string());
}

void CheckAgainstDriver(const UrConfig& ur, const DriverConfig& d) {
  const double servo_hz = 1.0 / d.servo_dt_s;
  if (std::abs(servo_hz - ur.output_frequency_hz) > 1e-6 * ur.output_frequency_hz) {
    throw std::invalid_argument("UR config: output_frequency_hz " + std::to_string(ur.output_frequency_hz) +
                                " differs from the driver's servo rate " + std::to_string(servo_hz) +
                                " Hz (--servo-hz): each setpoint is acknowledged by one data package");
  }
  // The x and z limits hold per axis, so the TCP's speed can reach sqrt(2) times them.
  if (std::sqrt(2.0) * d.limits.v_max_mps > ur.max_tcp_speed_mps) {
    throw std::invalid_argument("UR config: --v-max " + std::to_string(d.limits.v_max_mps) +
                                " m/s per axis allows a TCP speed above max_tcp_speed_mps " +
                                std::to_string(ur.max_tcp_speed_mps));
  }
  if (std::sqrt(2.0) * d.limits.a_max_mps2 > ur.max_tcp_accel_mps2) {
    throw std::invalid_argument("UR config: --a-max " + std::to_string(d.limits.a_max_mps2) +
                                " m/s^2 per axis allows a TCP acceleration above max_tcp_accel_mps2 " +
                                std::to_string(ur.max_tcp_accel_mps2));
  }
  const Workspace& a = d.workspace;
  const Workspace& b = ur.workspace;
  if (a.x_min_m < b.x_min_m || a.x_max_m > b.x_max_m || a.z_min_m < b.z_min_m || a.z_max_m > b.z_max_m ||
      a.theta_min_rad < b.theta_min_rad || a.theta_max_rad > b.theta_max_rad) {
    throw std::invalid_argument("UR config: the driver's workspace box (--x-min ... --theta-max) is not inside the "
                                "config's workspace");
  }
}

UrFrames::UrFrames(const UrConfig& config)
    : base_from_world_(config.base_from_world), r0_(config.tool_rotation_at_zero) {}

namespace {
// R_y(-theta): turns +x toward +z by theta.
Eigen::Matrix3d PlaneTurn(double theta) {
  return Eigen::AngleAxisd(-theta, Eigen::Vector3d::UnitY()).toRotationMatrix();
}
}  // namespace

std::array<double, 6> UrFrames::ToBase(const ArmPose& pose) const {
  Eigen::Isometry3d world_tcp = Eigen::Isometry3d::Identity();
  world_tcp.linear() = PlaneTurn(pose.theta_rad) * r0_;
  world_tcp.translation() = Eigen::Vector3d(pose.x_m, 0.0, pose.z_m);
  const Eigen::Isometry3d base_tcp = base_from_world_ * world_tcp;
  const Eigen::Vector3d rv = ToRotationVector(base_tcp.linear());
  const Eigen::Vector3d t = base_tcp.translation();
  return {t.x(), t.y(), t.z(), rv.x(), rv.y(), rv.z()};
}

PlanarProjection UrFrames::ToPlane(const std::array<double, 6>& tcp) const {
  Eigen::Isometry3d base_tcp = Eigen::Isometry3d::Identity();
  base_tcp.linear() = FromRotationVector(Eigen::Vector3d(tcp[3], tcp[4], tcp[5]));
  base_tcp.translation() = Eigen::Vector3d(tcp[0], tcp[1], tcp[2]);
  const Eigen::Isometry3d world_tcp = base_from_world_.inverse() * base_tcp;
  const Eigen::Matrix3d rel = world_tcp.linear() * r0_.transpose();
  const Eigen::Vector3d a = rel * Eigen::Vector3d::UnitX();
  PlanarProjection out;
  out.pose.x_m = world_tcp.translation().x();
  out.pose.z_m = world_tcp.translation().z();
  out.pose.theta_rad = std::atan2(a.z(), a.x());
  out.off_plane_m = std::abs(world_tcp.translation().y());
  out.off_plane_rad = Eigen::AngleAxisd(PlaneTurn(out.pose.theta_rad).transpose() * rel).angle();
  return out;
}

}  // namespace rockex::arm_driver
