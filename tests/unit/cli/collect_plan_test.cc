// CollectPlan: increments uniform within limits, kept in the capture box;
// approach target geometry; reproducible for a seed; number lists.
#include "cli/collect_plan.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rockex::cli {
namespace {

TEST(CollectPlan, IncrementsStayWithinLimitsAndCoverThem) {
  StepLimits l;  // dx [0, 0.02], dz +-0.01, dtheta +-0.05
  CollectPlan plan(l, CaptureBox{}, 0.0, 0.04, 7);
  double dx_min = 1, dx_max = -1, dz_min = 1, dz_max = -1, dt_min = 1, dt_max = -1, dx_sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const Increment u = plan.NextIncrement({0.3, 0.1, 0.0});
    ASSERT_GE(u.dx_m, 0.0);
    ASSERT_LE(u.dx_m, 0.02);
    ASSERT_LE(std::abs(u.dz_m), 0.01);
    ASSERT_LE(std::abs(u.dtheta_rad), 0.05);
    dx_min = std::min(dx_min, u.dx_m), dx_max = std::max(dx_max, u.dx_m);
    dz_min = std::min(dz_min, u.dz_m), dz_max = std::max(dz_max, u.dz_m);
    dt_min = std::min(dt_min, u.dtheta_rad), dt_max = std::max(dt_max, u.dtheta_rad);
    dx_sum += u.dx_m;
  }
  // Uniform: the extremes are reached to within 1 % and the mean is mid-range (se 0.00004).
  EXPECT_LT(dx_min, 0.0002);
  EXPECT_GT(dx_max, 0.0198);
  EXPECT_LT(dz_min, -0.0099);
  EXPECT_GT(dz_max, 0.0099);
  EXPECT_LT(dt_min, -0.0495);
  EXPECT_GT(dt_max, 0.0495);
  EXPECT_NEAR(dx_sum / n, 0.01, 0.0003);
}

TEST(CollectPlan, IncrementsKeepTheCaptureBox) {
  CaptureBox box;
  box.x_max_m = 0.305;
  box.z_min_m = 0.095;
  box.z_max_m = 0.105;
  box.theta_min_rad = -0.01;
  box.theta_max_rad = 0.01;
  CollectPlan plan(StepLimits{}, box, 0.0, 0.0, 3);
  for (int i = 0; i < 2000; ++i) {
    const BucketPose p{0.30, 0.10, 0.005};
    const Increment u = plan.NextIncrement(p);
    ASSERT_LE(p.x_m + u.dx_m, box.x_max_m + 1e-15);
    ASSERT_GE(u.dx_m, 0.0);
    ASSERT_GE(p.z_m + u.dz_m, box.z_min_m - 1e-15);
    ASSERT_LE(p.z_m + u.dz_m, box.z_max_m + 1e-15);
    ASSERT_GE(p.theta_rad + u.dtheta_rad, box.theta_min_rad - 1e-15);
    ASSERT_LE(p.theta_rad + u.dtheta_rad, box.theta_max_rad + 1e-15);
  }
  // Already past x_max: no forward motion at all.
  EXPECT_EQ(plan.NextIncrement({0.4, 0.1, 0.0}).dx_m, 0.0);
}

TEST(CollectPlan, ApproachTargetPutsTheCuttingEdgeBehindTheRock) {
  CollectPlan plan(StepLimits{}, CaptureBox{}, 0.01, 0.03, 11);
  for (int i = 0; i < 200; ++i) {
    const BucketPose t = plan.ApproachTarget(0.60, 0.18, 0.13);
    const double edge_gap = (0.60 - 0.09) - (t.x_m + kCaptureToEdgeM);
    ASSERT_GE(edge_gap, 0.01 - 1e-12);
    ASSERT_LE(edge_gap, 0.03 + 1e-12);
    EXPECT_EQ(t.z_m, 0.13);
    EXPECT_EQ(t.theta_rad, 0.0);
  }
}

TEST(CollectPlan, SameSeedSameSequence) {
  CollectPlan a(StepLimits{}, CaptureBox{}, 0.0, 0.04, 42), b(StepLimits{}, CaptureBox{}, 0.0, 0.04, 42);
  for (int i = 0; i < 50; ++i) {
    const Increment ua = a.NextIncrement({0.2, 0.1, 0}), ub = b.NextIncrement({0.2, 0.1, 0});
    ASSERT_EQ(ua.dx_m, ub.dx_m);
    ASSERT_EQ(ua.dz_m, ub.dz_m);
    ASSERT_EQ(ua.dtheta_rad, ub.dtheta_rad);
  }
}

TEST(CollectPlan, BadInput) {
  StepLimits neg;
  neg.dz_max_m = -0.1;
  EXPECT_THROW(CollectPlan(neg, CaptureBox{}, 0, 0, 1), std::invalid_argument);
  EXPECT_THROW(CollectPlan(StepLimits{}, CaptureBox{}, 0.05, 0.01, 1), std::invalid_argument);
  EXPECT_EQ(ParseNumberList("0.02,0.01,0.05", 3, "--limits"), (std::vector<double>{0.02, 0.01, 0.05}));
  EXPECT_THROW(ParseNumberList("0.02,abc,0.05", 3, "--limits"), std::invalid_argument);
  EXPECT_THROW(ParseNumberList("0.02,0.01", 3, "--limits"), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::cli
