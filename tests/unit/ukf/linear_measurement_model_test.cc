// LinearMeasurementModel through the UKF's Update is the Kalman update
// written out (also on an angle row across pi); bad H, R or angle rows throw.
#include "ukf/linear_measurement_model.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "ukf/angles.h"
#include "ukf/rock_measurement_model.h"
#include "ukf/ukf.h"

namespace rockex::ukf {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

MatrixXd Covariance3() {
  MatrixXd p(3, 3);
  p << 0.04, 0.01, -0.002, 0.01, 0.09, 0.003, -0.002, 0.003, 0.01;
  return p;
}

// z = H x + v with a 2 x 3 H: mean, covariance and NIS equal K = P H^T S^-1 to 1e-12.
TEST(LinearMeasurementModel, UpdateIsTheKalmanUpdate) {
  MatrixXd h(2, 3), r(2, 2);
  h << 1.0, 0.0, 0.5, 0.0, 2.0, -1.0;
  r << 0.01, 0.002, 0.002, 0.02;
  const LinearMeasurementModel model(h, r);
  UnscentedKalmanFilter ukf(3, {});
  const Eigen::Vector3d x(0.3, -0.1, 0.2);
  const MatrixXd p = Covariance3();
  ukf.Initialize(x, p);
  const Eigen::Vector2d z(0.45, -0.5);
  UpdateInfo info;
  ASSERT_TRUE(ukf.Update(model, z, &info).ok());

  const MatrixXd s = h * p * h.transpose() + r;
  const MatrixXd k = p * h.transpose() * s.inverse();
  const VectorXd nu = z - h * x;
  EXPECT_LT((ukf.mean() - (x + k * nu)).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((ukf.covariance() - (p - k * s * k.transpose())).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((info.innovation - nu).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_NEAR(info.nis, nu.dot(s.inverse() * nu), 1e-10);
}

// The bucket-angle model (H = e_3^T, an angle row): across pi the innovation
// is wrapped, and the update is the scalar Kalman step on the unwrapped angle.
TEST(LinearMeasurementModel, BucketAngleAcrossPi) {
  const double pi = std::numbers::pi;
  const LinearMeasurementModel model = BucketAngleMeasurementModel(1e-4);
  ASSERT_EQ(model.MeasurementDim(), 1);
  EXPECT_EQ(model.AngleRows(), std::vector<int>{0});
  UkfConfig cfg;
  cfg.state_angle_indices = {kThetaR, kThetaB};
  UnscentedKalmanFilter ukf(kStateDim, cfg);
  RockState x;
  x << 0.2, 0.01, 0.1, pi - 0.01, 0.15;
  RockCovariance p = RockCovariance::Identity() * 1e-4;
  p(kThetaB, kLambdaR) = p(kLambdaR, kThetaB) = 2e-5;  // lambda_r moves with theta_b through P
  ukf.Initialize(x, p);
  const double z = -pi + 0.01;  // 0.02 rad ahead, across the cut
  ASSERT_TRUE(ukf.Update(model, VectorXd::Constant(1, z)).ok());
  const double s = p(kThetaB, kThetaB) + 1e-4;
  const RockState k = p.col(kThetaB) / s;
  RockState expected = x + k * 0.02;
  expected(kThetaB) = WrapAngle(expected(kThetaB));
  EXPECT_LT((ukf.mean() - expected).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((ukf.covariance() - (p - k * p.row(kThetaB))).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_NEAR(ukf.mean()(kLambdaR), 0.15 + 2e-5 / 2e-4 * 0.02, 1e-12);
}

TEST(LinearMeasurementModel, BadInputThrows) {
  const MatrixXd h = MatrixXd::Identity(2, 3);
  EXPECT_THROW(LinearMeasurementModel(MatrixXd(0, 3), MatrixXd(0, 0)), std::invalid_argument);
  EXPECT_THROW(LinearMeasurementModel(h, MatrixXd::Identity(3, 3)), std::invalid_argument) << "R of the wrong size";
  MatrixXd asym = MatrixXd::Identity(2, 2);
  asym(0, 1) = 0.5;
  EXPECT_THROW(LinearMeasurementModel(h, asym), std::invalid_argument);
  EXPECT_THROW(LinearMeasurementModel(h, -MatrixXd::Identity(2, 2)), std::invalid_argument) << "R not PD";
  MatrixXd nan_h = h;
  nan_h(1, 1) = std::nan("");
  EXPECT_THROW(LinearMeasurementModel(nan_h, MatrixXd::Identity(2, 2)), std::invalid_argument);
  EXPECT_THROW(LinearMeasurementModel(h, MatrixXd::Identity(2, 2), {2}), std::invalid_argument);
  EXPECT_THROW(BucketAngleMeasurementModel(0.0), std::invalid_argument);
  EXPECT_THROW(BucketAngleMeasurementModel(std::nan("")), std::invalid_argument);
  const LinearMeasurementModel model(h, MatrixXd::Identity(2, 2));
  MatrixXd z;
  EXPECT_THROW(model.Measure(MatrixXd::Zero(5, 11), z), std::invalid_argument) << "a model of another state";
}

}  // namespace
}  // namespace rockex::ukf
