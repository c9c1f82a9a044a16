// ModelStatus over DDS into the domain tracker.
#include "model_client/model_status.h"

#include <cstring>

#include "dds/qos.h"

namespace rockex::model_client {

ModelStatusSample FromDds(const rockex_ModelStatus& m) {
  ModelStatusSample s;
  s.server_id = std::string(m.server_id, strnlen(m.server_id, sizeof m.server_id));
  s.model_id = std::string(m.model_id, strnlen(m.model_id, sizeof m.model_id));
  s.ready = m.ready;
  s.sparse = m.model_kind == rockex_MODEL_SPARSE_VARIATIONAL;
  s.training_size = m.training_size;
  s.inducing_size = m.inducing_size;
  for (std::size_t i = 0; i < s.input_min.size(); ++i) {
    s.input_min[i] = m.input_min[i];
    s.input_max[i] = m.input_max[i];
  }
  return s;
}

ModelStatusFeed::ModelStatusFeed(const dds::Participant& participant)
    : reader_(participant, dds::kModelPartition, dds::profile::Status(8)) {}

std::vector<std::string> ModelStatusFeed::Take() {
  std::vector<std::string> without_domain;
  for (auto& m : reader_.TakeValid()) {
    const ModelStatusSample s = FromDds(*m);
    if (!tracker_.Offer(s) && tracker_.warn_about(s.server_id)) without_domain.push_back(s.server_id);
  }
  return without_domain;
}

}  // namespace rockex::model_client
