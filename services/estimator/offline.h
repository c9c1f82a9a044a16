// The estimator core over a recording: RockPose, BucketState, BucketCommand
// and EpisodeEvent messages of an MCAP file (CDR, as the recorder stores
// them; topic "X" or ".../X") fed to EstimatorCore in log-time order, the
// log time standing in for the service's monotonic clock (it bounds the
// step-end pose wait). Used by `rockex estimate`.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "estimator/estimator_core.h"

namespace rockex::estimator {

struct OfflineStats {
  uint64_t messages = 0;      // rig messages fed to the core
  uint64_t undecodable = 0;   // skipped: CdrError
  uint64_t estimates = 0;
  uint64_t stale = 0;
};

// Throws recording::McapError when the file cannot be read and
// std::runtime_error when a rig channel is not CDR.
OfflineStats EstimateRecording(const std::string& mcap_path, EstimatorCore& core,
                               const std::function<void(const Estimate&)>& on_estimate);

}  // namespace rockex::estimator
