// Every rockex DDS type as JSON, field for field (enums by name, bounded
// strings as strings, sequences and arrays as arrays): what `rockex echo`
// prints and what tests compare.
#pragma once

#include <nlohmann/json.hpp>

#include "dds/types.h"

namespace rockex::dds {

nlohmann::json ToJson(const rockex_RockPose& s);
nlohmann::json ToJson(const rockex_BucketState& s);
nlohmann::json ToJson(const rockex_BucketCommand& s);
nlohmann::json ToJson(const rockex_ArmSetpoint& s);
nlohmann::json ToJson(const rockex_ArmFeedback& s);
nlohmann::json ToJson(const rockex_GroundTruth& s);
nlohmann::json ToJson(const rockex_SoilProfile& s);
nlohmann::json ToJson(const rockex_EpisodeEvent& s);
nlohmann::json ToJson(const rockex_SimResetRequest& s);
nlohmann::json ToJson(const rockex_SimResetReply& s);
nlohmann::json ToJson(const rockex_RockEstimate& s);
nlohmann::json ToJson(const rockex_ControllerState& s);
nlohmann::json ToJson(const rockex_ModelStatus& s);
nlohmann::json ToJson(const rockex_PredictRequest& s);
nlohmann::json ToJson(const rockex_PredictReply& s);
nlohmann::json ToJson(const rockex_ModelReloadRequest& s);
nlohmann::json ToJson(const rockex_ModelReloadReply& s);

const char* ToString(rockex_BucketMode v);
const char* ToString(rockex_CommandKind v);
const char* ToString(rockex_EpisodeEventKind v);
const char* ToString(rockex_SoilCondition v);
const char* ToString(rockex_ControllerStage v);
const char* ToString(rockex_EstimateNote v);
const char* ToString(rockex_DecisionNote v);
const char* ToString(rockex_ModelKind v);

}  // namespace rockex::dds
