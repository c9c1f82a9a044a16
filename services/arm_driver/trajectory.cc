// Straight-line trapezoidal servo trajectories and their smooth stop.
#include "services/arm_driver/trajectory.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace rockex::arm_driver {
namespace {

bool PositiveFinite(double v) { return std::isfinite(v) && v > 0.0; }

std::string Format(const char* fmt, double a, double b, double c = 0.0, double d = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, fmt, a, b, c, d);
  return buf;
}

}  // namespace

TrajectoryGenerator::TrajectoryGenerator(const ArmLimits& limits, double dt_s) : limits_(limits), dt_s_(dt_s) {
  if (!PositiveFinite(limits.v_max_mps) || !PositiveFinite(limits.omega_max_radps) ||
      !PositiveFinite(limits.a_max_mps2) || !PositiveFinite(limits.alpha_max_radps2)) {
    throw std::invalid_argument("TrajectoryGenerator: every velocity and acceleration limit must be finite and > 0");
  }
  if (!PositiveFinite(dt_s)) throw std::invalid_argument("TrajectoryGenerator: servo period must be finite and > 0");
}

void TrajectoryGenerator::Hold(const ArmPose& pose) {
  current_ = pose;
  p0_ = p1_ = pose;
}

std::string TrajectoryGenerator::Plan(const ArmPose& p0, const ArmPose& p1, double duration_s) {
  if (Active()) return "a move is already in progress";
  for (double v : {p0.x_m, p0.z_m, p0.theta_rad, p1.x_m, p1.z_m, p1.theta_rad, duration_s}) {
    if (!std::isfinite(v)) return "non-finite pose or duration";
  }
  const double n_real = duration_s / dt_s_;
  if (!(n_real >= 0.5)) return Format("duration %.4f s is shorter than half a servo period (%.4f s)", duration_s, dt_s_);
  if (n_real > 1e8) return "duration too long";
  const int n = static_cast<int>(std::llround(n_real));
  const double T = n * dt_s_;
  const double dx = p1.x_m - p0.x_m, dz = p1.z_m - p0.z_m, dth = p1.theta_rad - p0.theta_rad;

  const double k = std::max({std::abs(dx) / limits_.a_max_mps2, std::abs(dz) / limits_.a_max_mps2,
                             std::abs(dth) / limits_.alpha_max_radps2});
  const double disc = T * T - 4.0 * k;
  if (disc < 0.0) {
    // Smallest acceleration that does it: triangle profile, 4 |d| / T^2.
    const double need_lin = 4.0 * std::max(std::abs(dx), std::abs(dz)) / (T * T);
    const double need_ang = 4.0 * std::abs(dth) / (T * T);
    if (need_lin / limits_.a_max_mps2 >= need_ang / limits_.alpha_max_radps2) {
      return Format("acceleration limit: moving %.4f m in %.3f s needs >= %.3f m/s^2 > a_max %.3f m/s^2",
                    std::max(std::abs(dx), std::abs(dz)), T, need_lin, limits_.a_max_mps2);
    }
    return Format("acceleration limit: turning %.4f rad in %.3f s needs >= %.3f rad/s^2 > alpha_max %.3f rad/s^2",
                  std::abs(dth), T, need_ang, limits_.alpha_max_radps2);
  }
  const double ramp = k > 0.0 ? 0.5 * (T - std::sqrt(disc)) : 0.0;
  const double v_s = 1.0 / (T - ramp);
  const double tol = 1.0 + 1e-9;
  for (const auto& [name, d] : {std::pair{"x", dx}, std::pair{"z", dz}}) {
    if (std::abs(d) * v_s > limits_.v_max_mps * tol) {
      return std::string("velocity limit: ") + name +
             Format(" needs peak %.4f m/s (%.4f m in %.3f s) > v_max %.4f m/s", std::abs(d) * v_s, std::abs(d), T,
                    limits_.v_max_mps);
    }
  }
  if (std::abs(dth) * v_s > limits_.omega_max_radps * tol) {
    return Format("velocity limit: theta needs peak %.4f rad/s (%.4f rad in %.3f s) > omega_max %.4f rad/s",
                  std::abs(dth) * v_s, std::abs(dth), T, limits_.omega_max_radps);
  }
  p0_ = p0;
  p1_ = p1;
  current_ = p0;
  dx_ = dx;
  dz_ = dz;
  dth_ = dth;
  steps_ = n;
  step_ = 0;
  T_ = T;
  ramp_s_ = ramp;
  v_s_ = v_s;
  stopping_ = false;
  return {};
}

double TrajectoryGenerator::RateAtStep(int k) const {
  const double t = k * dt_s_;
  if (ramp_s_ <= 0.0) return v_s_;
  if (t < ramp_s_) return v_s_ * t / ramp_s_;
  if (t > T_ - ramp_s_) return v_s_ * std::max(0.0, T_ - t) / ramp_s_;
  return v_s_;
}

double TrajectoryGenerator::PathAt(int k) const {
  if (stopping_) {
    const double tau = std::min((k - stop_k0_) * dt_s_, stop_a_ > 0.0 ? stop_r0_ / stop_a_ : 0.0);
    return std::min(1.0, stop_s0_ + stop_r0_ * tau - 0.5 * stop_a_ * tau * tau);
  }
  if (k >= steps_) return 1.0;
  const double t = k * dt_s_;
  if (ramp_s_ <= 0.0) return t / T_;
  const double acc = v_s_ / ramp_s_;
  if (t < ramp_s_) return 0.5 * acc * t * t;
  if (t > T_ - ramp_s_) {
    const double r = T_ - t;
    return 1.0 - 0.5 * acc * r * r;
  }
  return 0.5 * v_s_ * ramp_s_ + v_s_ * (t - ramp_s_);
}

ArmSetpoint TrajectoryGenerator::Next() {
  ++step_;
  ArmSetpoint sp;
  sp.dt_s = dt_s_;
  const ArmPose prev = current_;
  if (!stopping_ && step_ == steps_) {
    current_ = p1_;  // exactly the target
  } else {
    const double s = PathAt(step_);
    current_ = ArmPose{p0_.x_m + dx_ * s, p0_.z_m + dz_ * s, p0_.theta_rad + dth_ * s};
  }
  sp.pose = current_;
  sp.velocity = ArmVelocity{(current_.x_m - prev.x_m) / dt_s_, (current_.z_m - prev.z_m) / dt_s_,
                            (current_.theta_rad - prev.theta_rad) / dt_s_};
  return sp;
}

void TrajectoryGenerator::BeginStop() {
  if (!Active() || stopping_) return;
  stop_k0_ = step_;
  stop_s0_ = PathAt(step_);
  stop_r0_ = RateAtStep(step_);
  double a = std::numeric_limits<double>::infinity();
  if (dx_ != 0.0) a = std::min(a, limits_.a_max_mps2 / std::abs(dx_));
  if (dz_ != 0.0) a = std::min(a, limits_.a_max_mps2 / std::abs(dz_));
  if (dth_ != 0.0) a = std::min(a, limits_.alpha_max_radps2 / std::abs(dth_));
  stopping_ = true;
  if (!std::isfinite(a) || stop_r0_ <= 0.0) {  // not moving along the path: stop here
    steps_ = step_;
    return;
  }
  stop_a_ = a;
  const double t_stop = stop_r0_ / a;
  steps_ = step_ + std::max(1, static_cast<int>(std::ceil(t_stop / dt_s_ - 1e-9)));
}

}  // namespace rockex::arm_driver
