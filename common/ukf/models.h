// The model interfaces the UKF is given: a transition (batched over all sigma
// points, with its additive process noise) and a measurement model (additive
// noise). Models are separate from the filter, as in mherb/kalman.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ukf/status.h"

namespace rockex::ukf {

// x_k = f(x_{k-1}, u_{k-1}) + w,  w ~ N(0, Q).
class TransitionModel {
 public:
  virtual ~TransitionModel() = default;
  // sigma_points: n x m, one sigma point per column (m = 2n+1); mean_weights:
  // the m weights Wm (column 0 is the mean point), for models whose Q is a
  // sigma-point average. Must fill `propagated` (n x m, f applied to every
  // column) and `process_noise` (n x n, symmetric PSD). Called ONCE per
  // filter predict, so a model can batch all points in one request.
  // Returns !ok (kModelFailed) instead of throwing on model trouble.
  virtual FilterStatus Propagate(const Eigen::MatrixXd& sigma_points, const Eigen::VectorXd& control,
                                 const Eigen::VectorXd& mean_weights, Eigen::MatrixXd& propagated,
                                 Eigen::MatrixXd& process_noise) = 0;
};

// z = h(x) + v,  v ~ N(0, R).
class MeasurementModel {
 public:
  virtual ~MeasurementModel() = default;
  virtual int MeasurementDim() const = 0;
  // sigma_points: n x m; fills `measurements` (MeasurementDim() x m).
  virtual void Measure(const Eigen::MatrixXd& sigma_points, Eigen::MatrixXd& measurements) const = 0;
  // R (MeasurementDim() x MeasurementDim(), symmetric PD).
  virtual Eigen::MatrixXd MeasurementNoise() const = 0;
  // Rows of z that are angles (rad), each in [0, MeasurementDim()): the
  // filter uses wrapped residuals and circular means for them. A property of
  // the model, not of the filter, so that one filter takes measurements of
  // different shapes (the rock pose, the bucket angle). Default: none.
  virtual std::vector<int> AngleRows() const { return {}; }
};

}  // namespace rockex::ukf
