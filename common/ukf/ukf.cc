// Generic additive-noise UKF.
#include "ukf/ukf.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ukf/angles.h"

namespace rockex::ukf {

namespace {

void CheckIndices(const std::vector<int>& indices, int dim, const char* what) {
  for (int i : indices) {
    if (i < 0 || i >= dim) {
      throw std::invalid_argument(std::string("UnscentedKalmanFilter: ") + what +
                                  " angle index out of range: " + std::to_string(i));
    }
  }
}

Eigen::MatrixXd Symmetrised(const Eigen::MatrixXd& m) { return 0.5 * (m + m.transpose()); }

}  // namespace

UnscentedKalmanFilter::UnscentedKalmanFilter(int state_dim, UkfConfig config)
    : n_(state_dim), config_(std::move(config)), weights_(MakeSigmaWeights(state_dim, config_.sigma)) {
  CheckIndices(config_.state_angle_indices, n_, "state");
}

void UnscentedKalmanFilter::Initialize(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance) {
  if (mean.size() != n_ || covariance.rows() != n_ || covariance.cols() != n_) {
    throw std::invalid_argument("UnscentedKalmanFilter::Initialize: size mismatch");
  }
  if (!mean.allFinite() || !covariance.allFinite()) {
    throw std::invalid_argument("UnscentedKalmanFilter::Initialize: non-finite mean or covariance");
  }
  const double scale = std::max(1.0, covariance.cwiseAbs().maxCoeff());
  if ((covariance - covariance.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale) {
    throw std::invalid_argument("UnscentedKalmanFilter::Initialize: covariance is not symmetric");
  }
  mean_ = mean;
  WrapRows(mean_, config_.state_angle_indices);
  covariance_ = Symmetrised(covariance);
  initialized_ = true;
}

void UnscentedKalmanFilter::SetMean(const Eigen::VectorXd& mean) {
  if (mean.size() != n_ || !mean.allFinite()) {
    throw std::invalid_argument("UnscentedKalmanFilter::SetMean: wrong size or non-finite");
  }
  mean_ = mean;
  WrapRows(mean_, config_.state_angle_indices);
}

FilterStatus UnscentedKalmanFilter::Predict(TransitionModel& transition, const Eigen::VectorXd& control) {
  if (!initialized_) return FilterStatus::Fail(FilterError::kNotInitialized, "Predict before Initialize");
  FilterStatus st = GenerateSigmaPoints(mean_, covariance_, weights_, sigma_);
  if (!st.ok()) return st;
  const Eigen::Index m = sigma_.cols();
  propagated_.resize(n_, m);
  process_noise_.setZero(n_, n_);
  st = transition.Propagate(sigma_, control, weights_.mean, propagated_, process_noise_);
  if (!st.ok()) {
    if (st.code == FilterError::kOk) st.code = FilterError::kModelFailed;
    return st;
  }
  if (propagated_.rows() != n_ || propagated_.cols() != m || process_noise_.rows() != n_ ||
      process_noise_.cols() != n_) {
    return FilterStatus::Fail(FilterError::kModelFailed, "transition returned wrongly sized matrices");
  }
  if (!propagated_.allFinite() || !process_noise_.allFinite()) {
    return FilterStatus::Fail(FilterError::kNonFinite, "transition returned non-finite values");
  }
  Eigen::VectorXd mean = WeightedMean(propagated_, weights_.mean, config_.state_angle_indices);
  const Eigen::MatrixXd res = Residuals(propagated_, mean, config_.state_angle_indices);
  Eigen::MatrixXd cov = res * weights_.covariance.asDiagonal() * res.transpose() + process_noise_;
  cov = Symmetrised(cov);
  if (!mean.allFinite() || !cov.allFinite()) {
    return FilterStatus::Fail(FilterError::kNonFinite, "predicted moments are not finite");
  }
  mean_ = std::move(mean);
  covariance_ = std::move(cov);
  return FilterStatus::Ok();
}

FilterStatus UnscentedKalmanFilter::Update(const MeasurementModel& measurement, const Eigen::VectorXd& z,
                                           UpdateInfo* info) {
  if (!initialized_) return FilterStatus::Fail(FilterError::kNotInitialized, "Update before Initialize");
  const int nz = measurement.MeasurementDim();
  if (z.size() != nz) throw std::invalid_argument("UnscentedKalmanFilter::Update: z has the wrong size");
  if (!z.allFinite()) throw std::invalid_argument("UnscentedKalmanFilter::Update: z is not finite");
  const std::vector<int> angle_rows = measurement.AngleRows();
  for (int i : angle_rows) {
    if (i < 0 || i >= nz) {
      throw std::invalid_argument("UnscentedKalmanFilter::Update: measurement angle row out of range: " +
                                  std::to_string(i));
    }
  }
  FilterStatus st = GenerateSigmaPoints(mean_, covariance_, weights_, sigma_);
  if (!st.ok()) return st;
  measured_.resize(nz, sigma_.cols());
  measurement.Measure(sigma_, measured_);
  const Eigen::MatrixXd r = measurement.MeasurementNoise();
  if (measured_.rows() != nz || measured_.cols() != sigma_.cols() || r.rows() != nz || r.cols() != nz) {
    return FilterStatus::Fail(FilterError::kModelFailed, "measurement model returned wrongly sized matrices");
  }
  if (!measured_.allFinite() || !r.allFinite()) {
    return FilterStatus::Fail(FilterError::kNonFinite, "measurement model returned non-finite values");
  }
  const Eigen::VectorXd z_hat = WeightedMean(measured_, weights_.mean, angle_rows);
  const Eigen::MatrixXd dz = Residuals(measured_, z_hat, angle_rows);
  const Eigen::MatrixXd dx = Residuals(sigma_, mean_, config_.state_angle_indices);
  const Eigen::MatrixXd s = Symmetrised(dz * weights_.covariance.asDiagonal() * dz.transpose() + r);
  const Eigen::MatrixXd pxz = dx * weights_.covariance.asDiagonal() * dz.transpose();
  Eigen::LLT<Eigen::MatrixXd> s_llt(s);
  if (s_llt.info() != Eigen::Success) {
    return FilterStatus::Fail(FilterError::kInnovationSingular,
                              "innovation covariance is not positive definite");
  }
  Eigen::VectorXd nu = z - z_hat;
  WrapRows(nu, angle_rows);
  // K = Pxz S^-1  <=>  K^T = S^-1 Pxz^T (S symmetric).
  const Eigen::MatrixXd gain = s_llt.solve(pxz.transpose()).transpose();
  Eigen::VectorXd mean = mean_ + gain * nu;
  WrapRows(mean, config_.state_angle_indices);
  const Eigen::MatrixXd cov = Symmetrised(covariance_ - gain * s * gain.transpose());
  const double nis = nu.dot(s_llt.solve(nu));
  if (!mean.allFinite() || !cov.allFinite() || !std::isfinite(nis)) {
    return FilterStatus::Fail(FilterError::kNonFinite, "updated moments are not finite");
  }
  mean_ = std::move(mean);
  covariance_ = cov;
  if (info != nullptr) {
    info->innovation = nu;
    info->innovation_covariance = s;
    info->nis = nis;
  }
  return FilterStatus::Ok();
}

}  // namespace rockex::ukf
