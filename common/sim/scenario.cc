// Scenario helpers.
#include "sim/scenario.h"

#include <stdexcept>

namespace rockex::sim {

const char* ToString(SoilCondition soil) {
  switch (soil) {
    case SoilCondition::kFlat:
      return "flat";
    case SoilCondition::kDisturbed:
      return "disturbed";
  }
  return "unknown";
}

SoilCondition ParseSoilCondition(const std::string& text) {
  if (text == "flat") return SoilCondition::kFlat;
  if (text == "disturbed") return SoilCondition::kDisturbed;
  throw std::invalid_argument("soil condition must be 'flat' or 'disturbed', got '" + text + "'");
}

Pose2 DefaultBucketStart(double rock_x_m, double surface_z_m) {
  return Pose2{rock_x_m - 0.30, surface_z_m + 0.02, 0.0};
}

}  // namespace rockex::sim
