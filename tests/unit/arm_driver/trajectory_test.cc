// TrajectoryGenerator: exact end pose, velocity/acceleration limits at every
// setpoint, no jumps, refusals with reasons, smooth stop along the path.
#include "services/arm_driver/trajectory.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace rockex::arm_driver {
namespace {

constexpr double kDt = 0.008;
constexpr double kTol = 1e-9;

ArmLimits Limits() { return ArmLimits{0.25, 0.5, 1.0, 2.0}; }

std::vector<ArmPose> RunAll(TrajectoryGenerator& g, const ArmPose& start, std::vector<ArmVelocity>* vel = nullptr) {
  std::vector<ArmPose> out{start};
  while (g.Active()) {
    const ArmSetpoint sp = g.Next();
    out.push_back(sp.pose);
    if (vel) vel->push_back(sp.velocity);
    EXPECT_DOUBLE_EQ(sp.dt_s, kDt);
  }
  return out;
}

// Every consecutive pair within v_max dt, every second difference within a_max dt^2.
void ExpectWithinLimits(const std::vector<ArmPose>& p, const ArmLimits& L) {
  for (std::size_t k = 1; k < p.size(); ++k) {
    EXPECT_LE(std::abs(p[k].x_m - p[k - 1].x_m), L.v_max_mps * kDt + kTol) << k;
    EXPECT_LE(std::abs(p[k].z_m - p[k - 1].z_m), L.v_max_mps * kDt + kTol) << k;
    EXPECT_LE(std::abs(p[k].theta_rad - p[k - 1].theta_rad), L.omega_max_radps * kDt + kTol) << k;
  }
  // Starts and ends at rest: pad with the end points repeated.
  std::vector<ArmPose> q = p;
  q.insert(q.begin(), p.front());
  q.push_back(p.back());
  for (std::size_t k = 1; k + 1 < q.size(); ++k) {
    auto dd = [&](auto f) { return std::abs(f(q[k + 1]) - 2 * f(q[k]) + f(q[k - 1])) / (kDt * kDt); };
    EXPECT_LE(dd([](const ArmPose& a) { return a.x_m; }), L.a_max_mps2 * (1 + 1e-6) + 1e-6) << k;
    EXPECT_LE(dd([](const ArmPose& a) { return a.z_m; }), L.a_max_mps2 * (1 + 1e-6) + 1e-6) << k;
    EXPECT_LE(dd([](const ArmPose& a) { return a.theta_rad; }), L.alpha_max_radps2 * (1 + 1e-6) + 1e-6) << k;
  }
}

TEST(Trajectory, RelativeStepEndsExactlyAtStartPlusDelta) {
  TrajectoryGenerator g(Limits(), kDt);
  const ArmPose start{0.3, 0.1, 0.05};
  const ArmPose target{0.3 + 0.02, 0.1 - 0.015, 0.05 + 0.1};  // paper-sized step: dL_b = 0.025 m
  ASSERT_EQ(g.Plan(start, target, 1.0), "");
  EXPECT_EQ(g.steps_total(), 125);
  const auto p = RunAll(g, start);
  ASSERT_EQ(p.size(), 126u);
  EXPECT_NEAR(p.back().x_m, start.x_m + 0.02, 1e-12);
  EXPECT_NEAR(p.back().z_m, start.z_m - 0.015, 1e-12);
  EXPECT_NEAR(p.back().theta_rad, start.theta_rad + 0.1, 1e-12);
  EXPECT_EQ(g.current().x_m, target.x_m);  // bit for bit
  ExpectWithinLimits(p, Limits());
}

TEST(Trajectory, RampIsShortestAllowedAndCruiseIsRaisedToKeepTheDisplacement) {
  // dx = 0.02 m over 1 s, a_max 1: k = 0.02, t_a = (1 - sqrt(1 - 0.08)) / 2 = 0.0204168...,
  // cruise 0.02 / (1 - t_a) = 0.020417 m/s instead of the nominal 0.02 m/s.
  TrajectoryGenerator g(Limits(), kDt);
  ASSERT_EQ(g.Plan({0, 0, 0}, {0.02, 0, 0}, 1.0), "");
  const double ta = (1.0 - std::sqrt(1.0 - 0.08)) / 2.0;
  EXPECT_NEAR(g.ramp_s(), ta, 1e-12);
  EXPECT_NEAR(g.peak_path_rate() * 0.02, 0.02 / (1.0 - ta), 1e-12);
  std::vector<ArmVelocity> v;
  RunAll(g, {0, 0, 0}, &v);
  // Mid-step: the cruise velocity, and the step covers the whole displacement.
  EXPECT_NEAR(v[62].vx_mps, 0.02 / (1.0 - ta), 1e-9);
  double sum = 0.0;
  for (const auto& x : v) sum += x.vx_mps * kDt;
  EXPECT_NEAR(sum, 0.02, 1e-12);
  EXPECT_LT(v.front().vx_mps, 0.02);  // the first period is inside the ramp
}

TEST(Trajectory, LimitsHoldAtEverySetpointForAnAggressiveMove) {
  const ArmLimits L = Limits();
  TrajectoryGenerator g(L, kDt);
  // Peak velocity close to v_max, a few ramps' worth of acceleration.
  const ArmPose start{0.0, 0.5, 0.0}, target{0.15, 0.5 - 0.12, 0.3};  // peak vx 0.184 m/s
  ASSERT_EQ(g.Plan(start, target, 1.0), "");
  const auto p = RunAll(g, start);
  ExpectWithinLimits(p, L);
  EXPECT_EQ(p.back().z_m, target.z_m);
}

TEST(Trajectory, DurationIsRoundedToWholeServoPeriods) {
  TrajectoryGenerator g(Limits(), kDt);
  ASSERT_EQ(g.Plan({0, 0, 0}, {0.01, 0, 0}, 0.5013), "");
  EXPECT_EQ(g.steps_total(), 63);  // 0.5013 / 0.008 = 62.66
  EXPECT_NE(g.Plan({0, 0, 0}, {0, 0, 0}, 0.003), "");  // under half a period: refused
}

TEST(Trajectory, RefusesMovesBeyondVelocityOrAccelerationWithReasons) {
  TrajectoryGenerator g(Limits(), kDt);
  // 0.24 m in 1 s: ramps of 0.4 s, peak 0.4 m/s > v_max 0.25.
  std::string why = g.Plan({0, 0, 0}, {0.24, 0, 0}, 1.0);
  EXPECT_NE(why.find("velocity limit: x"), std::string::npos) << why;  // 0.24/(1 - t_a) > 0.25
  why = g.Plan({0, 0, 0}, {0, 0.3, 0}, 1.0);
  EXPECT_NE(why.find("acceleration limit"), std::string::npos) << why;  // needs 1.2 m/s^2
  why = g.Plan({0, 0, 0}, {0, 0, 0.95}, 2.0);  // peak 0.551 rad/s
  EXPECT_NE(why.find("velocity limit: theta"), std::string::npos) << why;
  why = g.Plan({0, 0, 0}, {0, 0, 2.5}, 2.0);
  EXPECT_NE(why.find("acceleration limit: turning"), std::string::npos) << why;  // 4*2.5/4 = 2.5 > 2
  why = g.Plan({0, 0, 0}, {NAN, 0, 0}, 1.0);
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
  EXPECT_FALSE(g.Active());
  // The same distance over a longer step is fine.
  EXPECT_EQ(g.Plan({0, 0, 0}, {0.24, 0, 0}, 2.0), "");
}

TEST(Trajectory, StopDeceleratesAlongThePathWithinLimitsAndShortOfTheTarget) {
  const ArmLimits L = Limits();
  TrajectoryGenerator g(L, kDt);
  const ArmPose start{0.0, 0.0, 0.0}, target{0.15, -0.1, 0.3};
  ASSERT_EQ(g.Plan(start, target, 1.0), "");
  std::vector<ArmPose> p{start};
  for (int k = 0; k < 40; ++k) p.push_back(g.Next().pose);
  g.BeginStop();
  EXPECT_TRUE(g.stopping());
  while (g.Active()) p.push_back(g.Next().pose);
  ExpectWithinLimits(p, L);
  const ArmPose end = p.back();
  // On the segment start-target (same s for every axis), not past the target.
  const double s = end.x_m / 0.15;
  EXPECT_NEAR(end.z_m, -0.1 * s, 1e-12);  // same path fraction on every axis
  EXPECT_NEAR(end.theta_rad, 0.3 * s, 1e-12);
  EXPECT_GT(s, 0.0);
  EXPECT_LT(s, 1.0);
  // At rest: the last two setpoints coincide within the last ramp sample.
  const double v_end = std::abs(p[p.size() - 1].x_m - p[p.size() - 2].x_m) / kDt;
  EXPECT_LE(v_end, L.a_max_mps2 * kDt + 1e-9);
  EXPECT_EQ(g.current().x_m, end.x_m);
}

TEST(Trajectory, ZeroMoveHoldsThePoseForTheWholeDuration) {
  TrajectoryGenerator g(Limits(), kDt);
  const ArmPose start{0.5, 0.2, -0.1};
  ASSERT_EQ(g.Plan(start, start, 0.2), "");
  const auto p = RunAll(g, start);
  EXPECT_EQ(p.size(), 26u);
  for (const auto& q : p) EXPECT_EQ(q.x_m, 0.5);
}

TEST(Trajectory, BadLimitsThrow) {
  EXPECT_THROW(TrajectoryGenerator(ArmLimits{0.0, 1, 1, 1}, kDt), std::invalid_argument);
  EXPECT_THROW(TrajectoryGenerator(Limits(), -1.0), std::invalid_argument);
  EXPECT_THROW(TrajectoryGenerator(ArmLimits{1, 1, NAN, 1}, kDt), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::arm_driver
