// PredictRequest/PredictReply <-> the model server's plain types.
#include "model_server/predict_dds.h"

#include "dds/sample.h"

namespace rockex::model_server {
namespace {
void Assign(dds_sequence_double& seq, const Eigen::MatrixXd& m) {
  // Row-major: row i holds point i.
  const std::size_t n = static_cast<std::size_t>(m.size());
  seq._buffer = static_cast<double*>(dds_alloc(sizeof(double) * (n == 0 ? 1 : n)));
  seq._length = seq._maximum = static_cast<uint32_t>(n);
  seq._release = true;
  std::size_t k = 0;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) seq._buffer[k++] = m(r, c);
  }
}
}  // namespace

PredictQuery QueryOf(const rockex_PredictRequest& request) {
  PredictQuery q;
  q.n_points = request.n_points;
  if (request.inputs._buffer != nullptr) q.inputs = {request.inputs._buffer, request.inputs._length};
  q.want_gradient = request.want_gradient;
  return q;
}

void ToDds(const PredictAnswer& answer, rockex_PredictReply& reply) {
  reply.status = answer.status;
  dds::CopyString(reply.error, answer.error);
  reply.n_points = answer.n_points;
  dds::CopyString(reply.model_id, answer.model_id);
  reply.model_version = answer.model_version;
  if (answer.status != rockex_RPC_OK) return;
  const gp::BatchPrediction& p = answer.prediction;
  Assign(reply.mean, p.mean);
  Assign(reply.variance, p.variance);
  if (p.mean_gradient.size() > 0) Assign(reply.mean_gradient, p.mean_gradient);
  if (p.variance_gradient.size() > 0) Assign(reply.variance_gradient, p.variance_gradient);
}

}  // namespace rockex::model_server
