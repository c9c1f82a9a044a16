// Servo-rate straight-line trajectories for one bucket command, within the
// velocity and acceleration limits, and the smooth stop along them.
//
// A move from pose p0 to p1 (delta d = p1 - p0) over T = N * dt (the
// command's duration rounded to whole servo periods, N >= 1) follows
//
//   p(t) = p0 + d * s(t),  s: [0, T] -> [0, 1]
//
// where s is a symmetric trapezoid in velocity: s' ramps 0 -> v_s over t_a,
// stays at v_s, ramps back to 0 over the last t_a, with v_s = 1 / (T - t_a)
// so that s(T) = 1 exactly. This is the paper's piecewise-constant velocity
// u_b / T with short ramps at the segment boundaries: the cruise velocity is
// raised by T / (T - t_a) so that the achieved displacement equals the
// commanded one at the end (the last setpoint is p1 itself, bit for bit).
// t_a is the shortest ramp the acceleration limits allow:
//
//   |d_i| v_s / t_a <= a_i  for every axis i
//   <=>  t_a (T - t_a) >= k = max_i |d_i| / a_i
//   =>   t_a = (T - sqrt(T^2 - 4 k)) / 2       (feasible iff T^2 >= 4 k)
//
// and the peak velocity |d_i| v_s must be <= v_i. All axes share s, so the
// bucket moves on the straight segment p0-p1 (direction phi is kept) and,
// the workspace being a box, stays inside it when p0 and p1 are.
//
// ArmSetpoint k (k = 1..N) is p(k dt); its velocity is (p_k - p_{k-1}) / dt.
// Because p is C1 with |p_i''| <= a_i and |p_i'| <= v_i, consecutive
// setpoints differ by at most v_i dt and their velocities by at most a_i dt.
//
// BeginStop() replaces the rest of the move by the fastest stop along the
// same segment: s'' = -a_s with a_s = min_i a_i / |d_i| from the current
// (s, s'), so the deceleration respects every axis limit, the path stays on
// the segment, and the bucket stops no later (and no farther) than the plan.
#pragma once

#include <string>

#include "services/arm_driver/arm_types.h"

namespace rockex::arm_driver {

class TrajectoryGenerator {
 public:
  // Throws std::invalid_argument unless every limit and dt_s are finite and > 0.
  TrajectoryGenerator(const ArmLimits& limits, double dt_s);

  // Plans p0 -> p1 over duration_s (rounded to whole servo periods). Returns
  // an empty string on success, else the reason it cannot be done within the
  // limits (nothing changes then). Precondition: !Active(). Inputs must be
  // finite (checked by the caller; non-finite ones are refused here too).
  std::string Plan(const ArmPose& p0, const ArmPose& p1, double duration_s);

  // More setpoints to come.
  bool Active() const { return step_ < steps_; }
  // The next setpoint (seq left 0 for the caller). Precondition: Active().
  ArmSetpoint Next();
  // Decelerate along the path at the limit from the last emitted setpoint.
  // No-op when not Active().
  void BeginStop();
  bool stopping() const { return stopping_; }

  // The last emitted setpoint's pose: the held pose when not Active().
  const ArmPose& current() const { return current_; }
  // Sets the held pose. Precondition: !Active().
  void Hold(const ArmPose& pose);

  double dt_s() const { return dt_s_; }
  int steps_total() const { return steps_; }
  int steps_done() const { return step_; }
  double ramp_s() const { return ramp_s_; }
  // Peak path velocity v_s (1/s): peak velocity of axis i is |d_i| * v_s.
  double peak_path_rate() const { return v_s_; }

 private:
  double PathAt(int k) const;      // s at setpoint k of the current plan/stop
  double RateAtStep(int k) const;  // s' at setpoint k of the plan (before a stop)

  ArmLimits limits_;
  double dt_s_;
  ArmPose p0_, p1_, current_;
  double dx_ = 0.0, dz_ = 0.0, dth_ = 0.0;
  int steps_ = 0, step_ = 0;
  double T_ = 0.0, ramp_s_ = 0.0, v_s_ = 0.0;
  // Stop: s(k) = s0 + r0 tau - a tau^2 / 2, tau = min((k - k0) dt, r0 / a).
  bool stopping_ = false;
  int stop_k0_ = 0;
  double stop_s0_ = 0.0, stop_r0_ = 0.0, stop_a_ = 0.0;
};

}  // namespace rockex::arm_driver
