// Unscented transform of rock beliefs through the GP, batched over many
// (belief, command) pairs.
#include "control/gp_rollout.h"

#include <stdexcept>
#include <string>

#include "rig/features.h"
#include "ukf/angles.h"

namespace rockex::control {

namespace {

constexpr int kPoseDim = 3;  // [x_rb, z_rb, theta_r]
const std::vector<int> kPoseAngleRows = {ukf::kThetaR};

// The step's result from the sigma points `chi` (3 x m) of a belief whose
// exact part is (theta_b, lambda_r), and the model's rows for them.
BeliefStep Combine(const Eigen::MatrixXd& chi, const Eigen::VectorXd& wm, const Eigen::VectorXd& wc,
                   const RockState& mean, const Command& u, const Eigen::Ref<const Eigen::MatrixXd>& mu,
                   const Eigen::Ref<const Eigen::MatrixXd>& var, const CaptureMetric& metric) {
  const Eigen::MatrixXd y = chi + mu.transpose();  // 3 x m
  const Eigen::VectorXd m = ukf::WeightedMean(y, wm, kPoseAngleRows);
  const Eigen::MatrixXd r = ukf::Residuals(y, m, kPoseAngleRows);
  Eigen::Vector3d v = var.transpose() * wm;
  v = v.cwiseMax(var.colwise().minCoeff().transpose());
  Eigen::Matrix3d p = r * wc.asDiagonal() * r.transpose();
  p = 0.5 * (p + p.transpose()).eval();
  p.diagonal() += v;
  BeliefStep out;
  out.next.mean << m, util::WrapAngle(mean(ukf::kThetaB) + u(ukf::kDthetaB)), mean(ukf::kLambdaR);
  out.next.covariance = p;
  out.expected_distance_sq = CaptureCost(m(ukf::kXrb), m(ukf::kZrb), Eigen::Vector3d::Zero(), p.diagonal(), metric);
  return out;
}

}  // namespace

GpRollout::GpRollout(gp::BatchPredictor& predictor, ukf::SigmaPointParams sigma, CaptureMetric metric)
    : predictor_(predictor), weights_(ukf::MakeSigmaWeights(kPoseDim, sigma)), metric_(metric) {}

int GpRollout::RowsFor(const RockBelief& belief) { return belief.covariance.isZero(0.0) ? 1 : 2 * kPoseDim + 1; }

BeliefStep GpRollout::FromPrediction(const RockState& x, const Command& u, const Eigen::Vector3d& mean,
                                     const Eigen::Vector3d& variance, const CaptureMetric& metric) {
  const Eigen::MatrixXd chi = x.head<kPoseDim>();
  const Eigen::VectorXd wm = Eigen::VectorXd::Ones(1), wc = Eigen::VectorXd::Zero(1);
  return Combine(chi, wm, wc, x, u, mean.transpose(), variance.transpose(), metric);
}

gp::PredictStatus GpRollout::Step(const std::vector<RockBelief>& beliefs, const std::vector<Command>& commands,
                                  const StateDomain& domain, std::vector<BeliefStep>& out) {
  if (beliefs.empty() || beliefs.size() != commands.size()) {
    throw std::invalid_argument("GpRollout::Step: need as many commands as beliefs, at least one");
  }
  for (std::size_t i = 0; i < beliefs.size(); ++i) {
    const Eigen::Matrix3d& p = beliefs[i].covariance;
    if (!beliefs[i].mean.allFinite() || !p.allFinite() || !commands[i].allFinite()) {
      throw std::invalid_argument("GpRollout::Step: non-finite belief or command " + std::to_string(i));
    }
    if ((p - p.transpose()).cwiseAbs().maxCoeff() > 1e-9 * p.cwiseAbs().maxCoeff()) {
      throw std::invalid_argument("GpRollout::Step: asymmetric covariance " + std::to_string(i));
    }
  }
  // Sigma points of every belief, side by side; first[i] is belief i's first row.
  std::vector<Eigen::MatrixXd> chi(beliefs.size());
  std::vector<Eigen::Index> first(beliefs.size() + 1, 0);
  for (std::size_t i = 0; i < beliefs.size(); ++i) {
    const RockBelief& b = beliefs[i];
    if (RowsFor(b) == 1) {
      chi[i] = b.mean.head<kPoseDim>();
    } else {
      const ukf::FilterStatus st = ukf::GenerateSigmaPoints(b.mean.head<kPoseDim>(), b.covariance, weights_, chi[i]);
      if (!st.ok()) return {false, "belief " + std::to_string(i) + ": " + st.error};
    }
    first[i + 1] = first[i] + chi[i].cols();
  }
  const Eigen::Index rows = first.back();
  inputs_.resize(rows, gp::kInputDim);
  for (std::size_t i = 0; i < beliefs.size(); ++i) {
    const rig::BucketAction a =
        rig::CanonicalAction({commands[i](ukf::kPhi), commands[i](ukf::kDlB), commands[i](ukf::kDthetaB)});
    for (Eigen::Index j = 0; j < chi[i].cols(); ++j) {
      RockState x = beliefs[i].mean;
      x.head<kPoseDim>() = chi[i].col(j);
      x = x.cwiseMax(domain.min).cwiseMin(domain.max);
      inputs_.row(first[i] + j) << x.transpose(), a.phi_rad, a.dL_b_m, a.dtheta_b_rad;
    }
  }
  ++predict_calls_;
  rows_ += rows;
  const gp::PredictStatus st = predictor_.Predict(inputs_, /*want_gradient=*/false, prediction_);
  if (!st.ok) return {false, "predict failed: " + st.error};
  if (prediction_.mean.rows() != rows || prediction_.mean.cols() != gp::kOutputDim ||
      prediction_.variance.rows() != rows || prediction_.variance.cols() != gp::kOutputDim) {
    return {false, "predict returned a reply of the wrong shape"};
  }
  if (!prediction_.mean.allFinite() || !prediction_.variance.allFinite() ||
      (prediction_.variance.array() < 0.0).any()) {
    return {false, "predict returned non-finite or negative values"};
  }
  out.resize(beliefs.size());
  const Eigen::VectorXd point_w = Eigen::VectorXd::Ones(1), point_wc = Eigen::VectorXd::Zero(1);
  for (std::size_t i = 0; i < beliefs.size(); ++i) {
    const Eigen::Index m = chi[i].cols();
    const bool point = m == 1;
    out[i] = Combine(chi[i], point ? point_w : weights_.mean, point ? point_wc : weights_.covariance,
                     beliefs[i].mean, commands[i], prediction_.mean.middleRows(first[i], m),
                     prediction_.variance.middleRows(first[i], m), metric_);
  }
  return {};
}

}  // namespace rockex::control
