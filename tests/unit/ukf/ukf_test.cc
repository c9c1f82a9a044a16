// Tests for the generic UKF: equality with a Kalman filter on a linear
// model, a hand-computed unscented transform on a nonlinear model, angle
// wrapping and numerical-failure statuses.
#include "ukf/ukf.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "ukf/angles.h"

namespace rockex::ukf {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

class LinearTransition final : public TransitionModel {
 public:
  LinearTransition(MatrixXd f, MatrixXd b, MatrixXd q) : f_(std::move(f)), b_(std::move(b)), q_(std::move(q)) {}
  FilterStatus Propagate(const MatrixXd& sigma, const VectorXd& u, const VectorXd&, MatrixXd& out,
                         MatrixXd& q) override {
    out = (f_ * sigma).colwise() + b_ * u;
    q = q_;
    return FilterStatus::Ok();
  }

 private:
  MatrixXd f_, b_, q_;
};

class LinearMeasurement final : public MeasurementModel {
 public:
  LinearMeasurement(MatrixXd h, MatrixXd r) : h_(std::move(h)), r_(std::move(r)) {}
  int MeasurementDim() const override { return static_cast<int>(h_.rows()); }
  void Measure(const MatrixXd& sigma, MatrixXd& z) const override { z = h_ * sigma; }
  MatrixXd MeasurementNoise() const override { return r_; }

 private:
  MatrixXd h_, r_;
};

struct SigmaCase {
  double alpha, beta, kappa;
  // Sigma points chi_0 +- gamma L with gamma ~ alpha: rounding of chi_0 + delta
  // (relative error eps |x|) is amplified by the weights ~ 1 / alpha^2, so
  // alpha = 1e-3 gets 1e-8 relative to the state's magnitude.
  double tolerance = 1e-9;
};

class UkfLinear : public ::testing::TestWithParam<SigmaCase> {};

// On a linear-Gaussian model the UKF equals the Kalman filter (written out here) to 1e-9 over 300 steps.
TEST_P(UkfLinear, EqualsKalmanFilter) {
  const SigmaCase c = GetParam();
  MatrixXd f(3, 3), b(3, 1), q(3, 3), h(2, 3), r(2, 2);
  f << 1.0, 0.1, 0.005, 0.0, 1.0, 0.1, 0.0, 0.0, 0.98;
  b << 0.0, 0.005, 0.1;
  q << 1e-4, 2e-5, 0.0, 2e-5, 1e-3, 1e-5, 0.0, 1e-5, 1e-2;
  h << 1.0, 0.0, 0.0, 0.5, 0.0, 1.0;
  r << 0.04, 0.01, 0.01, 0.09;
  LinearTransition trans(f, b, q);
  LinearMeasurement meas(h, r);

  UkfConfig cfg;
  cfg.sigma = {c.alpha, c.beta, c.kappa};
  UnscentedKalmanFilter ukf(3, cfg);
  VectorXd x(3);
  x << 0.5, -0.2, 0.1;
  MatrixXd p = MatrixXd::Identity(3, 3) * 0.5;
  p(0, 1) = p(1, 0) = 0.1;
  ukf.Initialize(x, p);

  std::mt19937 rng(7);
  std::normal_distribution<double> n01(0.0, 1.0);
  VectorXd truth = x;
  for (int k = 0; k < 300; ++k) {
    VectorXd u(1);
    u << std::sin(0.05 * k);
    truth = f * truth + b * u + q.llt().matrixL() * VectorXd::NullaryExpr(3, [&] { return n01(rng); });
    const VectorXd z = h * truth + r.llt().matrixL() * VectorXd::NullaryExpr(2, [&] { return n01(rng); });
    // Kalman filter, independently.
    x = f * x + b * u;
    p = f * p * f.transpose() + q;
    const MatrixXd s = h * p * h.transpose() + r;
    const MatrixXd k_gain = p * h.transpose() * s.inverse();
    const VectorXd nu = z - h * x;
    const double nis_ref = nu.dot(s.inverse() * nu);
    x = x + k_gain * nu;
    p = (MatrixXd::Identity(3, 3) - k_gain * h) * p;
    p = 0.5 * (p + p.transpose()).eval();

    ASSERT_TRUE(ukf.Predict(trans, u).ok());
    UpdateInfo info;
    ASSERT_TRUE(ukf.Update(meas, z, &info).ok());
    const double tol = c.tolerance * std::max(1.0, x.cwiseAbs().maxCoeff());
    ASSERT_LT((ukf.mean() - x).cwiseAbs().maxCoeff(), tol) << "step " << k;
    ASSERT_LT((ukf.covariance() - p).cwiseAbs().maxCoeff(), c.tolerance) << "step " << k;
    ASSERT_NEAR(info.nis, nis_ref, 1e-6 * std::max(1.0, nis_ref)) << "step " << k;
    ASSERT_LT((info.innovation - nu).cwiseAbs().maxCoeff(), tol) << "step " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(SigmaParams, UkfLinear,
                         ::testing::Values(SigmaCase{1.0, 2.0, 0.0}, SigmaCase{0.5, 2.0, 0.0},
                                           SigmaCase{1e-2, 2.0, 0.0}, SigmaCase{1e-3, 2.0, 0.0, 1e-8},
                                           SigmaCase{1.0, 2.0, 3.0 - 3.0},
                                           SigmaCase{0.7, 0.0, 1.0}));

// f(x) = [x0 + 0.5 sin(x1), x1 + 0.2 x0^2], h(x) = |x|.
class NonlinearTransition final : public TransitionModel {
 public:
  FilterStatus Propagate(const MatrixXd& s, const VectorXd&, const VectorXd&, MatrixXd& out, MatrixXd& q) override {
    out.resize(2, s.cols());
    for (Eigen::Index i = 0; i < s.cols(); ++i) {
      out(0, i) = s(0, i) + 0.5 * std::sin(s(1, i));
      out(1, i) = s(1, i) + 0.2 * s(0, i) * s(0, i);
    }
    q = Eigen::Vector2d(0.01, 0.02).asDiagonal();
    return FilterStatus::Ok();
  }
};
class RangeMeasurement final : public MeasurementModel {
 public:
  int MeasurementDim() const override { return 1; }
  void Measure(const MatrixXd& s, MatrixXd& z) const override { z = s.colwise().norm(); }
  MatrixXd MeasurementNoise() const override { return MatrixXd::Constant(1, 1, 0.05); }
};

// A 2-D unscented transform with hand-coded sigma points (n = 2, alpha = 0.8, beta = 2, kappa = 1).
TEST(UkfNonlinear, MatchesHandCodedUnscentedTransform) {
  const double a0 = 0.8, b0 = 2.0, k0 = 1.0, n = 2.0;
  const double lam = a0 * a0 * (n + k0) - n;
  const double wm0 = lam / (n + lam), wc0 = wm0 + 1 - a0 * a0 + b0, wi = 1.0 / (2 * (n + lam));
  const double wm[5] = {wm0, wi, wi, wi, wi};
  const double wc[5] = {wc0, wi, wi, wi, wi};
  auto sigma = [&](double m0, double m1, double p00, double p01, double p11, double pts[5][2]) {
    // Lower Cholesky of (n + lambda) P, by hand.
    const double l00 = std::sqrt((n + lam) * p00);
    const double l10 = (n + lam) * p01 / l00;
    const double l11 = std::sqrt((n + lam) * p11 - l10 * l10);
    const double c[2][2] = {{l00, l10}, {0.0, l11}};  // c[col][row]
    pts[0][0] = m0; pts[0][1] = m1;
    for (int j = 0; j < 2; ++j) {
      pts[1 + j][0] = m0 + c[j][0]; pts[1 + j][1] = m1 + c[j][1];
      pts[3 + j][0] = m0 - c[j][0]; pts[3 + j][1] = m1 - c[j][1];
    }
  };
  const double x0 = 0.3, x1 = -0.6, p00 = 0.2, p01 = 0.05, p11 = 0.3;
  double pts[5][2];
  sigma(x0, x1, p00, p01, p11, pts);
  double y[5][2];
  double ym0 = 0, ym1 = 0;
  for (int i = 0; i < 5; ++i) {
    y[i][0] = pts[i][0] + 0.5 * std::sin(pts[i][1]);
    y[i][1] = pts[i][1] + 0.2 * pts[i][0] * pts[i][0];
    ym0 += wm[i] * y[i][0];
    ym1 += wm[i] * y[i][1];
  }
  double c00 = 0.01, c01 = 0.0, c11 = 0.02;
  for (int i = 0; i < 5; ++i) {
    c00 += wc[i] * (y[i][0] - ym0) * (y[i][0] - ym0);
    c01 += wc[i] * (y[i][0] - ym0) * (y[i][1] - ym1);
    c11 += wc[i] * (y[i][1] - ym1) * (y[i][1] - ym1);
  }
  // Update with a range measurement z = 1.1.
  sigma(ym0, ym1, c00, c01, c11, pts);
  double zs[5], zm = 0;
  for (int i = 0; i < 5; ++i) {
    zs[i] = std::hypot(pts[i][0], pts[i][1]);
    zm += wm[i] * zs[i];
  }
  double s = 0.05, px0 = 0, px1 = 0;
  for (int i = 0; i < 5; ++i) {
    s += wc[i] * (zs[i] - zm) * (zs[i] - zm);
    px0 += wc[i] * (pts[i][0] - ym0) * (zs[i] - zm);
    px1 += wc[i] * (pts[i][1] - ym1) * (zs[i] - zm);
  }
  const double zmeas = 1.1, k0g = px0 / s, k1g = px1 / s;
  const double u0 = ym0 + k0g * (zmeas - zm), u1 = ym1 + k1g * (zmeas - zm);
  const double q00 = c00 - k0g * s * k0g, q01 = c01 - k0g * s * k1g, q11 = c11 - k1g * s * k1g;

  UkfConfig cfg;
  cfg.sigma = {a0, b0, k0};
  UnscentedKalmanFilter ukf(2, cfg);
  MatrixXd p0(2, 2);
  p0 << p00, p01, p01, p11;
  ukf.Initialize(Eigen::Vector2d(x0, x1), p0);
  NonlinearTransition f;
  ASSERT_TRUE(ukf.Predict(f, VectorXd()).ok());
  EXPECT_NEAR(ukf.mean()(0), ym0, 1e-12);
  EXPECT_NEAR(ukf.mean()(1), ym1, 1e-12);
  EXPECT_NEAR(ukf.covariance()(0, 0), c00, 1e-12);
  EXPECT_NEAR(ukf.covariance()(0, 1), c01, 1e-12);
  EXPECT_NEAR(ukf.covariance()(1, 1), c11, 1e-12);
  RangeMeasurement h;
  UpdateInfo info;
  ASSERT_TRUE(ukf.Update(h, VectorXd::Constant(1, zmeas), &info).ok());
  EXPECT_NEAR(info.innovation(0), zmeas - zm, 1e-12);
  EXPECT_NEAR(info.nis, (zmeas - zm) * (zmeas - zm) / s, 1e-12);
  EXPECT_NEAR(ukf.mean()(0), u0, 1e-12);
  EXPECT_NEAR(ukf.mean()(1), u1, 1e-12);
  EXPECT_NEAR(ukf.covariance()(0, 0), q00, 1e-12);
  EXPECT_NEAR(ukf.covariance()(0, 1), q01, 1e-12);
  EXPECT_NEAR(ukf.covariance()(1, 1), q11, 1e-12);
}

// x = [theta, omega]: theta += omega.
class RotationTransition final : public TransitionModel {
 public:
  FilterStatus Propagate(const MatrixXd& s, const VectorXd&, const VectorXd&, MatrixXd& out, MatrixXd& q) override {
    out = s;
    out.row(0) += s.row(1);
    q = Eigen::Vector2d(1e-6, 1e-8).asDiagonal();
    return FilterStatus::Ok();
  }
};
class AngleMeasurement final : public MeasurementModel {
 public:
  int MeasurementDim() const override { return 1; }
  void Measure(const MatrixXd& s, MatrixXd& z) const override { z = s.topRows(1); }
  MatrixXd MeasurementNoise() const override { return MatrixXd::Constant(1, 1, 1e-4); }
  std::vector<int> AngleRows() const override { return {0}; }
};

// Crossing +pi: the mean wraps to -pi + 0.05 and the variance stays that of the unwrapped linear case.
TEST(UkfAngles, MeanAndCovarianceAcrossPi) {
  UkfConfig cfg;
  cfg.state_angle_indices = {0};
  UnscentedKalmanFilter ukf(2, cfg);
  const double pi = std::numbers::pi;
  ukf.Initialize(Eigen::Vector2d(pi - 0.05, 0.1), Eigen::Vector2d(1e-4, 1e-4).asDiagonal().toDenseMatrix());
  RotationTransition f;
  ASSERT_TRUE(ukf.Predict(f, VectorXd()).ok());
  // Linear reference without wrapping: theta = pi + 0.05, var = 1e-4 + 1e-4 + 1e-6.
  EXPECT_NEAR(ukf.mean()(0), -pi + 0.05, 1e-12);
  EXPECT_NEAR(ukf.covariance()(0, 0), 2e-4 + 1e-6, 1e-12);
  EXPECT_NEAR(ukf.covariance()(0, 1), 1e-4, 1e-12);
  // A measurement just across the cut gives a small innovation, not ~2 pi.
  AngleMeasurement h;
  UpdateInfo info;
  ASSERT_TRUE(ukf.Update(h, VectorXd::Constant(1, -pi + 0.06), &info).ok());
  // z = -pi + 0.06, predicted -pi + 0.05: innovation 0.01.
  EXPECT_NEAR(info.innovation(0), 0.01, 1e-9);
  const double s = 2e-4 + 1e-6 + 1e-4;
  EXPECT_NEAR(ukf.mean()(0), -pi + 0.05 + (2e-4 + 1e-6) / s * 0.01, 1e-9);
  // And a measurement of +pi - 0.01 (same physical angle as -pi - 0.01): innovation -0.06 + ...
  UpdateInfo info2;
  const double before = ukf.mean()(0);
  ASSERT_TRUE(ukf.Update(h, VectorXd::Constant(1, pi - 0.01), &info2).ok());
  EXPECT_NEAR(info2.innovation(0), WrapAngle(pi - 0.01 - before), 1e-9);
  EXPECT_LT(std::abs(info2.innovation(0)), 0.1);
  EXPECT_GE(ukf.mean()(0), -pi);
  EXPECT_LT(ukf.mean()(0), pi);
}

// The angle rows are the measurement model's: one filter takes z = [x1, theta]
// (angle in row 1) and z = theta (angle in row 0), each wrapped across pi.
class PositionAndAngle final : public MeasurementModel {
 public:
  int MeasurementDim() const override { return 2; }
  void Measure(const MatrixXd& s, MatrixXd& z) const override { z = s.colwise().reverse(); }  // [x1, theta]
  MatrixXd MeasurementNoise() const override { return Eigen::Vector2d(1e-4, 1e-4).asDiagonal(); }
  std::vector<int> AngleRows() const override { return {1}; }
};
TEST(UkfAngles, AngleRowsBelongToTheMeasurementModel) {
  UkfConfig cfg;
  cfg.state_angle_indices = {0};
  UnscentedKalmanFilter ukf(2, cfg);
  const double pi = std::numbers::pi;
  ukf.Initialize(Eigen::Vector2d(pi - 0.01, 0.1), Eigen::Vector2d(1e-4, 1e-4).asDiagonal().toDenseMatrix());
  PositionAndAngle two;
  UpdateInfo info;
  ASSERT_TRUE(ukf.Update(two, Eigen::Vector2d(0.1, -pi + 0.01), &info).ok());
  EXPECT_NEAR(info.innovation(1), 0.02, 1e-9) << "row 1 of this model is the angle";
  EXPECT_NEAR(info.innovation(0), 0.0, 1e-12);
  AngleMeasurement one;
  const double before = ukf.mean()(0);
  ASSERT_TRUE(ukf.Update(one, VectorXd::Constant(1, -pi + 0.02), &info).ok());
  EXPECT_NEAR(info.innovation(0), WrapAngle(-pi + 0.02 - before), 1e-9) << "row 0 of this one";
  EXPECT_LT(std::abs(info.innovation(0)), 0.05);
}

TEST(UkfAngles, CircularMeanOfPointsStraddlingPi) {
  const double pi = std::numbers::pi;
  MatrixXd pts(1, 3);
  pts << pi - 0.1, pi - 0.1, -pi + 0.1;
  Eigen::Vector3d w(0.0, 0.5, 0.5);
  EXPECT_NEAR(std::abs(WeightedMean(pts, w, {0})(0)), pi, 1e-12);
  pts << 0.2, pi - 0.1, -pi + 0.3;  // mean of pi - 0.1 and pi + 0.3 = pi + 0.1 -> -pi + 0.1
  EXPECT_NEAR(WeightedMean(pts, w, {0})(0), -pi + 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(3 * pi + 0.2), -pi + 0.2, 1e-12);
  EXPECT_NEAR(WrapAngle(-0.3), -0.3, 1e-15);
}

class NegativeNoiseTransition final : public TransitionModel {
 public:
  FilterStatus Propagate(const MatrixXd& s, const VectorXd&, const VectorXd&, MatrixXd& out, MatrixXd& q) override {
    out = s;
    q = -10.0 * MatrixXd::Identity(s.rows(), s.rows());
    return FilterStatus::Ok();
  }
};
class FailingTransition final : public TransitionModel {
 public:
  FilterStatus Propagate(const MatrixXd&, const VectorXd&, const VectorXd&, MatrixXd&, MatrixXd&) override {
    return FilterStatus::Fail(FilterError::kModelFailed, "server unreachable");
  }
};
class NanTransition final : public TransitionModel {
 public:
  FilterStatus Propagate(const MatrixXd& s, const VectorXd&, const VectorXd&, MatrixXd& out, MatrixXd& q) override {
    out = s;
    out(0, 1) = std::nan("");
    q = MatrixXd::Zero(s.rows(), s.rows());
    return FilterStatus::Ok();
  }
};

// A non-PD covariance is reported as kCholeskyFailed (no assert), and the state is untouched.
TEST(UkfFailures, CholeskyFailureIsAStatus) {
  UnscentedKalmanFilter ukf(2, {});
  const MatrixXd bad = Eigen::Vector2d(1.0, -1.0).asDiagonal();
  ukf.Initialize(Eigen::Vector2d(1, 2), bad);
  RotationTransition f;
  const FilterStatus st = ukf.Predict(f, VectorXd());
  EXPECT_EQ(st.code, FilterError::kCholeskyFailed);
  EXPECT_EQ(ukf.mean(), Eigen::Vector2d(1, 2));
  EXPECT_EQ(ukf.covariance(), bad);
  AngleMeasurement h;
  EXPECT_EQ(ukf.Update(h, VectorXd::Constant(1, 0.0)).code, FilterError::kCholeskyFailed);
}

TEST(UkfFailures, IndefiniteAfterNegativeProcessNoiseFailsNextStep) {
  UnscentedKalmanFilter ukf(2, {});
  ukf.Initialize(Eigen::Vector2d(0, 0), MatrixXd::Identity(2, 2));
  NegativeNoiseTransition f;
  ASSERT_TRUE(ukf.Predict(f, VectorXd()).ok());
  const MatrixXd p = ukf.covariance();
  EXPECT_EQ(ukf.Predict(f, VectorXd()).code, FilterError::kCholeskyFailed);
  EXPECT_EQ(ukf.covariance(), p);
}

TEST(UkfFailures, ModelFailureAndNanArePropagated) {
  UnscentedKalmanFilter ukf(2, {});
  ukf.Initialize(Eigen::Vector2d(0, 0), MatrixXd::Identity(2, 2));
  FailingTransition failing;
  const FilterStatus st = ukf.Predict(failing, VectorXd());
  EXPECT_EQ(st.code, FilterError::kModelFailed);
  EXPECT_EQ(st.error, "server unreachable");
  NanTransition nan_model;
  EXPECT_EQ(ukf.Predict(nan_model, VectorXd()).code, FilterError::kNonFinite);
  EXPECT_EQ(ukf.mean(), Eigen::Vector2d(0, 0));
}

TEST(UkfFailures, SingularInnovationIsAStatus) {
  UnscentedKalmanFilter ukf(2, {});
  ukf.Initialize(Eigen::Vector2d(0, 0), MatrixXd::Identity(2, 2));
  LinearMeasurement h(MatrixXd::Identity(2, 2), -5.0 * MatrixXd::Identity(2, 2));
  EXPECT_EQ(ukf.Update(h, Eigen::Vector2d(0.1, 0.1)).code, FilterError::kInnovationSingular);
}

TEST(UkfFailures, BadCallerInputThrows) {
  EXPECT_THROW(UnscentedKalmanFilter(2, UkfConfig{{}, {2}}), std::invalid_argument);
  UnscentedKalmanFilter ukf(2, {});
  EXPECT_EQ(ukf.Predict(*std::make_unique<RotationTransition>(), VectorXd()).code, FilterError::kNotInitialized);
  EXPECT_THROW(ukf.Initialize(Eigen::Vector3d::Zero(), MatrixXd::Identity(2, 2)), std::invalid_argument);
  MatrixXd asym(2, 2);
  asym << 1.0, 0.5, 0.0, 1.0;
  EXPECT_THROW(ukf.Initialize(Eigen::Vector2d::Zero(), asym), std::invalid_argument);
  ukf.Initialize(Eigen::Vector2d::Zero(), MatrixXd::Identity(2, 2));
  AngleMeasurement h;
  EXPECT_THROW(ukf.Update(h, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(ukf.Update(h, VectorXd::Constant(1, std::nan(""))), std::invalid_argument);
  struct BadAngleRow final : public MeasurementModel {
    int MeasurementDim() const override { return 1; }
    void Measure(const MatrixXd& s, MatrixXd& z) const override { z = s.topRows(1); }
    MatrixXd MeasurementNoise() const override { return MatrixXd::Constant(1, 1, 1e-4); }
    std::vector<int> AngleRows() const override { return {1}; }
  } bad_row;
  const VectorXd mean = ukf.mean();
  EXPECT_THROW(ukf.Update(bad_row, VectorXd::Zero(1)), std::invalid_argument);
  EXPECT_EQ(ukf.mean(), mean);
}

}  // namespace
}  // namespace rockex::ukf
