// The batched-prediction interface every consumer of the rock-motion model
// uses (UKF, controller, tools), whether the model is in-process or served
// over DDS by model_server.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <string_view>

namespace rockex::gp {

inline constexpr int kInputDim = 8;   // xi = [x_rb, z_rb, theta_r, theta_b, lambda_r, phi, dL_b, dtheta_b]
inline constexpr int kOutputDim = 3;  // y = [dx_rb, dz_rb, dtheta_r]
// The names used in dataset CSV headers, model files and tool output.
inline constexpr std::array<std::string_view, kInputDim> kInputNames = {
    "x_rb", "z_rb", "theta_r", "theta_b", "lambda_r", "phi", "dL_b", "dtheta_b"};
inline constexpr std::array<std::string_view, kOutputDim> kOutputNames = {"dx_rb", "dz_rb", "dtheta_r"};

// Row i of every matrix belongs to input row i.
struct BatchPrediction {
  Eigen::MatrixXd mean;      // n x 3, E[y] (eq. 8 plus the prior mean)
  Eigen::MatrixXd variance;  // n x 3, predictive Var[y] = latent (eq. 9) + noise variance
  // Only when asked for: d mean_j / d xi and d variance_j / d xi, as n x (3*8),
  // column j*8 + d is the derivative of output j with respect to input d.
  Eigen::MatrixXd mean_gradient;
  Eigen::MatrixXd variance_gradient;
};

struct PredictStatus {
  bool ok = true;
  std::string error;  // why not, when !ok (bad input, server unreachable, ...)
};

// Precondition for Predict: inputs is n x 8 with finite values, n >= 1.
class BatchPredictor {
 public:
  virtual ~BatchPredictor() = default;
  // Fills `out` for all rows of `inputs`. Never throws on numerical trouble or
  // an unreachable server: returns a status saying why.
  virtual PredictStatus Predict(const Eigen::MatrixXd& inputs, bool want_gradient,
                                BatchPrediction& out) = 0;
};

}  // namespace rockex::gp
