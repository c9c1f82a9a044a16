// FitCalibration: recovers a known transform from exact and noisy pairs,
// reports the residual, refuses degenerate input.
#include "natnet/calibration_fit.h"

#include <gtest/gtest.h>

#include <random>

namespace rockex::natnet {
namespace {

// A rig: Motive Y-up, the mocap origin 0.4 m behind, 0.1 m below the world's,
// and 0.05 rad of yaw (a ground plane not quite aligned with the pit).
Calibration Truth() {
  const Eigen::Quaterniond yaw(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()));
  return Calibration(yaw * Calibration::MotiveYUp().rotation(), Eigen::Vector3d(-0.4, 0.02, -0.1));
}

// Arm poses on the bucket plane (world y = 0) and where the mocap sees them.
void Pairs(double noise_m, std::vector<Eigen::Vector3d>& mocap, std::vector<Eigen::Vector3d>& world) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> n(0.0, noise_m);
  const Calibration c = Truth();
  for (double x : {0.2, 0.5, 0.8}) {
    for (double z : {-0.05, 0.15, 0.35}) {
      const Eigen::Vector3d w(x, 0.0, z);
      world.push_back(w);
      mocap.push_back(c.PointToMocap(w) + (noise_m > 0 ? Eigen::Vector3d(n(rng), n(rng), n(rng)) : Eigen::Vector3d::Zero()));
    }
  }
}

TEST(CalibrationFit, RecoversAKnownTransformFromCoplanarPairs) {
  std::vector<Eigen::Vector3d> mocap, world;
  Pairs(0.0, mocap, world);
  const CalibrationFit fit = FitCalibration(mocap, world);
  EXPECT_LT(fit.rms_residual_m, 1e-12);
  EXPECT_LT(fit.calibration.rotation().angularDistance(Truth().rotation()), 1e-9);
  EXPECT_LT((fit.calibration.translation_m() - Truth().translation_m()).norm(), 1e-12);
}

TEST(CalibrationFit, NoisyPairsGiveAResidualOfTheNoise) {
  std::vector<Eigen::Vector3d> mocap, world;
  Pairs(0.001, mocap, world);  // 1 mm per axis
  const CalibrationFit fit = FitCalibration(mocap, world);
  EXPECT_GT(fit.rms_residual_m, 0.0005);
  EXPECT_LT(fit.rms_residual_m, 0.003);
  EXPECT_EQ(fit.residuals_m.size(), 9u);
  EXPECT_LT((fit.calibration.translation_m() - Truth().translation_m()).norm(), 0.003);
}

TEST(CalibrationFit, RefusesTooFewMismatchedOrCollinearPairs) {
  std::vector<Eigen::Vector3d> a{{0, 0, 0}, {1, 0, 0}}, b{{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(FitCalibration(a, b), std::invalid_argument);
  a.push_back({2, 0, 0});
  EXPECT_THROW(FitCalibration(a, b), std::invalid_argument);
  b.push_back({2, 0, 0});
  EXPECT_THROW(FitCalibration(a, b), std::invalid_argument);  // collinear
}

}  // namespace
}  // namespace rockex::natnet
