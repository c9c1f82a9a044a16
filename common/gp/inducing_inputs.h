// The initial inducing inputs of a sparse GP: a k-means++ choice of M
// training rows (Arthur & Vassilvitskii 2007), spread over the data so
// that every region has a nearby inducing input.
#pragma once

#include <Eigen/Core>
#include <cstdint>

namespace rockex::gp {

// M distinct rows of `inputs` (N x D, finite): the first uniformly at
// random, each next one with probability proportional to its squared
// distance to the nearest row chosen so far (rows that duplicate a chosen
// one are picked only once nothing else is left). Distances are Euclidean
// in the coordinates given: pass standardised or length-scaled inputs.
// Deterministic for a seed. O(N M D). Throws std::invalid_argument unless
// 1 <= M <= N and the inputs are finite.
Eigen::MatrixXd ChooseInducingInputs(const Eigen::MatrixXd& inputs, Eigen::Index m, std::uint64_t seed);

}  // namespace rockex::gp
