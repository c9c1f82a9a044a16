// DDS samples (idl/rig.idl, idl/estimation.idl) <-> the estimator core's
// plain types. Shared by the service and the offline `rockex estimate`.
#pragma once

#include "estimation.h"
#include "estimator/estimator_types.h"
#include "rig.h"

namespace rockex::estimator {

RockPoseSample FromDds(const rockex_RockPose& m);
BucketStateSample FromDds(const rockex_BucketState& m);
BucketCommandSample FromDds(const rockex_BucketCommand& m);
EpisodeEventSample FromDds(const rockex_EpisodeEvent& m);
// Fills every field of `out` (strings truncated to their bounds).
void ToDds(const Estimate& e, rockex_RockEstimate& out);
// The inverse, for consumers (optimizer, tests).
Estimate FromDds(const rockex_RockEstimate& m);

}  // namespace rockex::estimator
