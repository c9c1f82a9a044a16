// Every rockex DDS type with its topic name: the one place that ties the IDL
// (idl/*.idl, generated into rig.h, estimation.h, model.h; rpc_status.h has
// the rpc status codes, no types) to topic names.
// idl/README.md tables the same names with their QoS and partitions.
#pragma once

#include <string>

#include "dds/topic_traits.h"
#include "estimation.h"
#include "model.h"
#include "rig.h"
#include "rpc_status.h"

namespace rockex::dds {

#define ROCKEX_TOPIC(Type, topic_name)                                             \
  template <>                                                                      \
  struct TopicTraits<rockex_##Type> {                                              \
    static const dds_topic_descriptor_t* Descriptor() { return &rockex_##Type##_desc; } \
    static constexpr const char* kTopic = topic_name;                              \
    static constexpr const char* kTypeName = "rockex::" #Type;                     \
  };

// Rig partition "rig/<rig_id>".
ROCKEX_TOPIC(RockPose, "RockPose")
ROCKEX_TOPIC(BucketState, "BucketState")
ROCKEX_TOPIC(BucketCommand, "BucketCommand")
ROCKEX_TOPIC(ArmSetpoint, "ArmSetpoint")
ROCKEX_TOPIC(ArmFeedback, "ArmFeedback")
ROCKEX_TOPIC(GroundTruth, "GroundTruth")
ROCKEX_TOPIC(SoilProfile, "SoilProfile")
ROCKEX_TOPIC(EpisodeEvent, "EpisodeEvent")
ROCKEX_TOPIC(RockEstimate, "RockEstimate")
ROCKEX_TOPIC(ControllerState, "ControllerState")
ROCKEX_TOPIC(SimResetRequest, "rq/SimReset")
ROCKEX_TOPIC(SimResetReply, "rr/SimReset")
// Model partition "model".
ROCKEX_TOPIC(ModelStatus, "ModelStatus")
ROCKEX_TOPIC(PredictRequest, "rq/Predict")
ROCKEX_TOPIC(PredictReply, "rr/Predict")
ROCKEX_TOPIC(ModelReloadRequest, "rq/ModelReload")
ROCKEX_TOPIC(ModelReloadReply, "rr/ModelReload")
// The test-only Echo pair: dds/echo_types.h.

#undef ROCKEX_TOPIC

inline constexpr const char* kModelPartition = "model";
inline std::string RigPartition(const std::string& rig_id) { return "rig/" + rig_id; }

}  // namespace rockex::dds
