// The estimator core over a recording: RockPose, BucketState, BucketCommand
// and EpisodeEvent messages of an MCAP file (CDR, as the recorder stores
// them; topic "X" or ".../X") fed to EstimatorCore in log-time order, the
// log time standing in for the service's monotonic clock (it bounds the
// step-end pose wait). Used by `rockex estimate`.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "estimator/estimator_core.h"

namespace rockex::estimator {

// An EpisodeEvent BEGIN of the recording: which rock the episode had.
struct RecordedEpisode {
  uint32_t episode = 0;
  std::string rock_id;
  double rock_length_m = 0.0;  // ground truth lambda_r from the rig (0 when unknown)
  std::string scenario;
};

struct OfflineStats {
  uint64_t messages = 0;      // rig messages fed to the core
  uint64_t undecodable = 0;   // skipped: the bytes do not decode as their type (dds::DecodeCdr), or an enum
                              // field names no IDL value (dds::FromDds)
  uint64_t estimates = 0;
  uint64_t stale = 0;
  std::vector<RecordedEpisode> episodes;  // BEGINs that began an episode (rig/episode_tracker.h), in log order
};

// Samples are decoded by Cyclone's own CDR validation (dds::DecodeCdr, XCDR1
// or XCDR2, either byte order); an undecodable one is counted and skipped.
// Throws recording::McapError when the file cannot be read and
// std::runtime_error when a rig channel is not CDR.
OfflineStats EstimateRecording(const std::string& mcap_path, EstimatorCore& core,
                               const std::function<void(const rig::RockEstimate&)>& on_estimate);

}  // namespace rockex::estimator
