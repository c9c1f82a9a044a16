// Analytic stand-ins for the GP rock-motion model, with exact input
// gradients, for the control tests and benchmarks.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "gp/predictor.h"

namespace rockex::control::testing {

// Base: fills mean/variance/gradients row by row from a per-row function.
class RowPredictor : public gp::BatchPredictor {
 public:
  gp::PredictStatus Predict(const Eigen::MatrixXd& in, bool want_gradient, gp::BatchPrediction& out) override {
    ++calls;
    rows += in.rows();
    if (fail) return {false, "injected failure"};
    const Eigen::Index n = in.rows();
    out.mean.resize(n, 3);
    out.variance.resize(n, 3);
    out.mean_gradient.setZero(want_gradient ? n : 0, 24);
    out.variance_gradient.setZero(want_gradient ? n : 0, 24);
    Eigen::Matrix<double, 1, 24> gm, gv;
    for (Eigen::Index i = 0; i < n; ++i) {
      min_dl_seen = std::min(min_dl_seen, in(i, 6));
      Eigen::Vector3d m, v;
      gm.setZero();
      gv.setZero();
      Row(in.row(i), m, v, gm, gv);
      out.mean.row(i) = m.transpose();
      out.variance.row(i) = v.transpose();
      if (want_gradient) {
        out.mean_gradient.row(i) = gm;
        out.variance_gradient.row(i) = gv;
      }
    }
    return {};
  }
  virtual void Row(const Eigen::Matrix<double, 1, 8>& xi, Eigen::Vector3d& m, Eigen::Vector3d& v,
                   Eigen::Matrix<double, 1, 24>& gm, Eigen::Matrix<double, 1, 24>& gv) const = 0;
  int calls = 0;
  long rows = 0;
  bool fail = false;
  double min_dl_seen = std::numeric_limits<double>::infinity();  // smallest dL_b asked about
};

// The rock stays put: the relative position changes by minus the bucket
// move, dx_rb = -dL cos(phi), dz_rb = -dL sin(phi); constant variance.
// Global optimum of J: phi = atan2(z_rb, x_rb), dL = min(r_R, dL_max).
class StillRockPredictor final : public RowPredictor {
 public:
  explicit StillRockPredictor(double variance = 1e-6) : variance_(variance) {}
  void Row(const Eigen::Matrix<double, 1, 8>& xi, Eigen::Vector3d& m, Eigen::Vector3d& v,
           Eigen::Matrix<double, 1, 24>& gm, Eigen::Matrix<double, 1, 24>&) const override {
    const double phi = xi(5), dl = xi(6);
    m << -dl * std::cos(phi), -dl * std::sin(phi), 0.0;
    v.setConstant(variance_);
    gm(0 * 8 + 5) = dl * std::sin(phi);
    gm(0 * 8 + 6) = -std::cos(phi);
    gm(1 * 8 + 5) = -dl * std::cos(phi);
    gm(1 * 8 + 6) = -std::sin(phi);
  }

 private:
  double variance_;
};

// The rock does not move relative to the bucket (mean 0), and the model's
// uncertainty is a double well in phi, plus quadratics in dL and dtheta:
//   Var dx = v0 + c [ (phi - pl)^2 (phi - pg)^2 + b (phi - pg)^2 + (dL - dl*)^2 / s_l^2 + (dth - dth*)^2 / s_t^2 ].
// Global minimum at (pg, dl*, dth*) with J = x^2 + z^2 + 2 v0; a local
// minimum near phi ~ 0.1 catches a local method started at phi = 0.
class DoubleWellPredictor final : public RowPredictor {
 public:
  static constexpr double kV0 = 1e-10, kC = 1e-4, kPl = 0.3, kPg = -2.0, kB = 0.5;
  static constexpr double kDlStar = 0.015, kSl = 0.01, kDthStar = 0.03, kSt = 0.05;
  void Row(const Eigen::Matrix<double, 1, 8>& xi, Eigen::Vector3d& m, Eigen::Vector3d& v,
           Eigen::Matrix<double, 1, 24>&, Eigen::Matrix<double, 1, 24>& gv) const override {
    const double p = xi(5), dl = xi(6), dt = xi(7);
    const double a = p - kPl, g = p - kPg;
    const double f = a * a * g * g + kB * g * g + (dl - kDlStar) * (dl - kDlStar) / (kSl * kSl) +
                     (dt - kDthStar) * (dt - kDthStar) / (kSt * kSt);
    m.setZero();
    v << kV0 + kC * f, kV0, 1e-4;
    gv(5) = kC * (2 * a * g * g + 2 * a * a * g + 2 * kB * g);
    gv(6) = kC * 2 * (dl - kDlStar) / (kSl * kSl);
    gv(7) = kC * 2 * (dt - kDthStar) / (kSt * kSt);
  }
};

}  // namespace rockex::control::testing
