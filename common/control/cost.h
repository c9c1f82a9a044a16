// The capture cost of the paper's controller (eq. 21-22) and its gradient
// with respect to the command, from one GP prediction.
//
//   xi(x^, u) = [x^_rb, z^_rb, theta^_r, theta^_b, lambda^_r, phi, dL_b, dtheta_b]   (eq. 19)
//   J(u | x^) = E[(x_rb + dx_rb)^2 + (z_rb + dz_rb)^2]                               (eq. 21)
//             = Var[dx_rb] + Var[dz_rb] + (x_rb + E[dx_rb])^2 + (z_rb + E[dz_rb])^2  (eq. 22)
// in m^2; x_rb = x_rock - x_bucket_ref, so x_rb + dx_rb is the next relative position.
//   dJ/du_k = dVar_x/du_k + dVar_z/du_k + 2 (x_rb + E dx) dE dx/du_k + 2 (z_rb + E dz) dE dz/du_k,
// where d/du_k is the GP input-gradient column 5 + k (d xi / d u picks columns 5, 6, 7).
// With a CaptureMetric of z weight w (default 1: the paper's J, exactly),
//   J_w(u | x^) = Var[dx_rb] + w Var[dz_rb] + (x_rb + E[dx_rb])^2 + w (z_rb + E[dz_rb])^2,
// the expected squared distance in the metric d^2 = x^2 + w z^2.
#pragma once

#include <Eigen/Core>

#include "gp/predictor.h"
#include "ukf/rock_state.h"

namespace rockex::control {

using ukf::Command;
using ukf::RockState;
using GpInput = Eigen::Matrix<double, 1, gp::kInputDim>;

GpInput BuildGpInput(const RockState& x_hat, const Command& u);

// The distance that J minimises and that the capture test (r_R < r_S)
// measures: d^2 = x_rb^2 + z_weight z_rb^2. The paper's is Euclidean
// (z_weight = 1). A z_weight > 1 makes a height error cost more than the
// same error along the digging direction: the scripted scoop captures a rock
// that is level with the capture point 0.1 m ahead of it, not one the bucket
// has dived 0.06-0.09 m below (each of the 4 such scoops on disturbed soil
// left the rock outside: tuning seed 5, bucket-kinematic demo model), yet
// both are within r_S = 0.13 m.
struct CaptureMetric {
  double z_weight = 1.0;  // > 0, finite
};
// sqrt(x^2 + z_weight z^2) (m).
double CaptureDistance(double x_rb_m, double z_rb_m, const CaptureMetric& metric);

// mean, variance: one prediction row [dx_rb, dz_rb, dtheta_r] (m, m, rad; m^2, m^2, rad^2).
double CaptureCost(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean, const Eigen::Vector3d& variance,
                   const CaptureMetric& metric = {});

// mean_gradient, variance_gradient: one row (1 x 24) of BatchPrediction's
// gradient matrices (column j*8 + d = d output_j / d xi_d). Returns dJ/du.
Eigen::Vector3d CaptureCostGradient(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean,
                                    const Eigen::Ref<const Eigen::RowVectorXd>& mean_gradient,
                                    const Eigen::Ref<const Eigen::RowVectorXd>& variance_gradient,
                                    const CaptureMetric& metric = {});

// The residual r = [x_rb + E dx_rb, sqrt(w) (z_rb + E dz_rb)] and its Jacobian
// dr/du (2 x 3), for Gauss-Newton models of J (J = Var terms + |r|^2).
Eigen::Vector2d CaptureResidual(double x_rb_m, double z_rb_m, const Eigen::Vector3d& mean,
                                const CaptureMetric& metric = {});
Eigen::Matrix<double, 2, 3> ResidualJacobian(const Eigen::Ref<const Eigen::RowVectorXd>& mean_gradient,
                                             const CaptureMetric& metric = {});
// d(Var dx + w Var dz)/du, and the variance sum itself.
Eigen::RowVector3d VarianceSumGradient(const Eigen::Ref<const Eigen::RowVectorXd>& variance_gradient,
                                       const CaptureMetric& metric = {});
double VarianceSum(const Eigen::Vector3d& variance, const CaptureMetric& metric = {});

}  // namespace rockex::control
