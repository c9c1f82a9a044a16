// Probabilistic model metrics of the paper's evaluation (eq. 23-24), one
// output at a time.
#pragma once

#include <Eigen/Core>

namespace rockex::gp {

// eq. 23: NMSE = sum_j (y_j - mean_j)^2 / sum_j (y_j - training_mean)^2, where
// training_mean is the mean training observation (ybar). Dimensionless;
// 1 is "no better than predicting ybar". Throws std::invalid_argument on
// size mismatch, empty input or a zero denominator.
double NormalisedMeanSquaredError(const Eigen::VectorXd& observed, const Eigen::VectorXd& mean, double training_mean);

// eq. 24: NLPD = -1/n sum_j log N(y_j; mean_j, variance_j), in nats, with the
// predictive variance (latent + noise). Lower is better; negative for
// outputs with small variances. Throws std::invalid_argument on size
// mismatch, empty input or a non-positive variance.
double NegativeLogPredictiveDensity(const Eigen::VectorXd& observed, const Eigen::VectorXd& mean,
                                    const Eigen::VectorXd& variance);

}  // namespace rockex::gp
