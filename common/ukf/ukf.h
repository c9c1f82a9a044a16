// A generic unscented Kalman filter with additive process and measurement
// noise (Julier & Uhlmann; scaled sigma points of van der Merwe), the filter
// behind eq. 15 of the paper.
//
// Predict:  chi = sigma(x, P);  chi' = f(chi, u)  (one batched model call);
//           x- = sum Wm chi',   P- = sum Wc (chi' - x-)(chi' - x-)^T + Q.
// Update:   chi = sigma(x-, P-) (redrawn, so Q is represented);  Z = h(chi);
//           z^ = sum Wm Z,  S = sum Wc (Z - z^)(Z - z^)^T + R,
//           Pxz = sum Wc (chi - x-)(Z - z^)^T,  K = Pxz S^-1,
//           nu = z - z^,  x+ = x- + K nu,  P+ = P- - K S K^T,
//           NIS = nu^T S^-1 nu  (chi-square with dim(z) dof when consistent).
// Rows listed as angles (state rows in UkfConfig, measurement rows by each
// MeasurementModel::AngleRows) use wrapped residuals and circular means (see
// angles.h); their means are kept in (-pi, pi].
// Covariances are symmetrised after every operation. On any failure the
// filter state is left exactly as before the call (strong guarantee).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ukf/models.h"
#include "ukf/sigma_points.h"
#include "ukf/status.h"

namespace rockex::ukf {

struct UkfConfig {
  SigmaPointParams sigma;
  std::vector<int> state_angle_indices;  // rows of x that are angles (rad)
};

// What one Update computed (for logging, gating and consistency checks).
struct UpdateInfo {
  Eigen::VectorXd innovation;             // nu = z - z^ (angles wrapped)
  Eigen::MatrixXd innovation_covariance;  // S
  double nis = 0.0;                       // nu^T S^-1 nu
};

class UnscentedKalmanFilter {
 public:
  // Throws std::invalid_argument if state_dim < 1, sigma parameters are out
  // of range (see SigmaPointParams) or an angle index is outside the state.
  UnscentedKalmanFilter(int state_dim, UkfConfig config);

  // Throws std::invalid_argument on wrong sizes, non-finite values or an
  // asymmetric covariance (|P - P^T| > 1e-9 max|P|). Positive definiteness is
  // numerical: a non-PD covariance shows as kCholeskyFailed at the next step.
  void Initialize(const Eigen::VectorXd& mean, const Eigen::MatrixXd& covariance);

  // Time update with control `control` (passed to the model unchanged).
  FilterStatus Predict(TransitionModel& transition, const Eigen::VectorXd& control);

  // Measurement update with z (size MeasurementDim(); throws
  // std::invalid_argument on a wrong size, a non-finite z or an angle row
  // outside [0, MeasurementDim())). `info` may be null. Any model whose
  // measurement is z = H x + v (e.g. LinearMeasurementModel) gets exactly
  // the Kalman update, to rounding: its sigma points carry P's first two
  // moments through H exactly.
  FilterStatus Update(const MeasurementModel& measurement, const Eigen::VectorXd& z,
                      UpdateInfo* info = nullptr);

  bool initialized() const { return initialized_; }
  int state_dim() const { return n_; }
  const Eigen::VectorXd& mean() const { return mean_; }
  const Eigen::MatrixXd& covariance() const { return covariance_; }
  const SigmaWeights& weights() const { return weights_; }
  const UkfConfig& config() const { return config_; }

  // Overwrites the mean (e.g. a projection onto constraints by a wrapper);
  // throws std::invalid_argument on a wrong size or non-finite value.
  void SetMean(const Eigen::VectorXd& mean);

 private:
  int n_;
  UkfConfig config_;
  SigmaWeights weights_;
  bool initialized_ = false;
  Eigen::VectorXd mean_;
  Eigen::MatrixXd covariance_;
  // Scratch buffers, reused between steps to avoid allocations.
  Eigen::MatrixXd sigma_;
  Eigen::MatrixXd propagated_;
  Eigen::MatrixXd process_noise_;
  Eigen::MatrixXd measured_;
};

}  // namespace rockex::ukf
