// NMSE and NLPD (see metrics.h).
#include "gp/metrics.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace rockex::gp {

double NormalisedMeanSquaredError(const Eigen::VectorXd& observed, const Eigen::VectorXd& mean, double training_mean) {
  if (observed.size() == 0 || observed.size() != mean.size()) {
    throw std::invalid_argument("NMSE: need equally long, non-empty observed and mean vectors");
  }
  const double denominator = (observed.array() - training_mean).square().sum();
  if (!(denominator > 0.0)) throw std::invalid_argument("NMSE: observations all equal the training mean");
  return (observed - mean).squaredNorm() / denominator;
}

double NegativeLogPredictiveDensity(const Eigen::VectorXd& observed, const Eigen::VectorXd& mean,
                                    const Eigen::VectorXd& variance) {
  if (observed.size() == 0 || observed.size() != mean.size() || observed.size() != variance.size()) {
    throw std::invalid_argument("NLPD: need equally long, non-empty vectors");
  }
  if (!(variance.array() > 0.0).all()) throw std::invalid_argument("NLPD: variances must be > 0");
  const Eigen::ArrayXd r2 = (observed - mean).array().square();
  const Eigen::ArrayXd nlp = 0.5 * (2.0 * std::numbers::pi * variance.array()).log() + 0.5 * r2 / variance.array();
  return nlp.mean();
}

}  // namespace rockex::gp
