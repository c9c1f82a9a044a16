// ModelStatus from DDS (partition "model", transient-local) into a
// ModelDomainTracker: the reader and conversion a service needs to follow
// the domain of the model it predicts with (model_domain.h).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "dds/endpoint.h"
#include "dds/participant.h"
#include "dds/types.h"
#include "model_client/model_domain.h"

namespace rockex::model_client {

// The fields of a ModelStatus sample the domain needs (strings bounded by
// their arrays even without a terminator).
ModelStatusSample FromDds(const rockex_ModelStatus& m);

class ModelStatusFeed {
 public:
  explicit ModelStatusFeed(const dds::Participant& participant);
  // Waits (bounded) for a status sample to take.
  bool WaitForStatus(std::chrono::nanoseconds timeout) const { return reader_.WaitForData(timeout); }
  // Offers every status that arrived to tracker(); returns the ids of ready
  // servers that publish no usable domain, each once (for a warning).
  std::vector<std::string> Take();
  ModelDomainTracker& tracker() { return tracker_; }
  const ModelDomainTracker& tracker() const { return tracker_; }
  dds_entity_t condition() const { return reader_.condition(); }

 private:
  dds::Reader<rockex_ModelStatus> reader_;
  ModelDomainTracker tracker_;
};

}  // namespace rockex::model_client
