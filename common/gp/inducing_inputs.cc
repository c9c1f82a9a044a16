// k-means++ seeding (see inducing_inputs.h).
#include "gp/inducing_inputs.h"

#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace rockex::gp {

Eigen::MatrixXd ChooseInducingInputs(const Eigen::MatrixXd& inputs, Eigen::Index m, std::uint64_t seed) {
  const Eigen::Index n = inputs.rows();
  if (m < 1 || m > n) {
    throw std::invalid_argument("inducing inputs: need 1 <= M <= N, got M = " + std::to_string(m) + " for N = " +
                                std::to_string(n));
  }
  if (!inputs.allFinite()) throw std::invalid_argument("inducing inputs: training inputs are not finite");
  std::mt19937_64 rng(seed);
  std::vector<char> chosen(static_cast<std::size_t>(n), 0);
  Eigen::VectorXd nearest = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  Eigen::MatrixXd z(m, inputs.cols());
  Eigen::Index pick = std::uniform_int_distribution<Eigen::Index>(0, n - 1)(rng);
  for (Eigen::Index k = 0; k < m; ++k) {
    chosen[static_cast<std::size_t>(pick)] = 1;
    z.row(k) = inputs.row(pick);
    if (k + 1 == m) break;
    nearest = nearest.cwiseMin((inputs.rowwise() - inputs.row(pick)).rowwise().squaredNorm());
    for (Eigen::Index i = 0; i < n; ++i) {
      if (chosen[static_cast<std::size_t>(i)]) nearest[i] = 0.0;
    }
    const double total = nearest.sum();
    if (total > 0.0) {
      double target = std::uniform_real_distribution<double>(0.0, total)(rng);
      pick = -1;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (nearest[i] <= 0.0) continue;
        pick = i;  // the last row with weight, should rounding leave target > 0
        target -= nearest[i];
        if (target < 0.0) break;
      }
    } else {  // every unchosen row duplicates a chosen one: take the next unchosen row
      const Eigen::Index skip = std::uniform_int_distribution<Eigen::Index>(0, n - k - 2)(rng);
      pick = -1;
      for (Eigen::Index i = 0, seen = 0; i < n; ++i) {
        if (chosen[static_cast<std::size_t>(i)]) continue;
        if (seen++ == skip) {
          pick = i;
          break;
        }
      }
    }
  }
  return z;
}

}  // namespace rockex::gp
