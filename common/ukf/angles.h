// Angle helpers shared by the UKF: wrapped residuals and circular means of
// weighted sigma points.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "util/angle.h"

namespace rockex::ukf {

// The project's one wrap, to (-pi, pi] (util/angle.h).
using util::WrapAngle;

// Weighted mean of the columns of `points` (d x m) with weights w (m, sum 1;
// weights may be negative, as scaled sigma points have). Rows listed in
// `angle_rows` are averaged as angles: the circular mean
//   atan2(sum_i w_i sin(a_i), sum_i w_i cos(a_i)),
// evaluated about column 0 as reference (rotation invariant, so identical in
// exact arithmetic, but free of cancellation when w_0 is large and negative),
// then wrapped to (-pi, pi]. Other rows use the arithmetic mean written as
// p_0 + sum_i w_i (p_i - p_0), which is again the same in exact arithmetic
// and stable when |w_0| >> 1 (small alpha).
Eigen::VectorXd WeightedMean(const Eigen::MatrixXd& points, const Eigen::VectorXd& weights,
                             const std::vector<int>& angle_rows);

// Residuals points.col(i) - mean, with rows in `angle_rows` wrapped to (-pi, pi].
Eigen::MatrixXd Residuals(const Eigen::MatrixXd& points, const Eigen::VectorXd& mean,
                          const std::vector<int>& angle_rows);

// v with the rows in `angle_rows` wrapped to (-pi, pi], in place.
void WrapRows(Eigen::Ref<Eigen::VectorXd> v, const std::vector<int>& angle_rows);

}  // namespace rockex::ukf
