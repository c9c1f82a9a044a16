#include "cli/collect_plan.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace rockex::cli {
namespace {
bool FiniteNonNegative(double v) { return std::isfinite(v) && v >= 0.0; }

// d from v kept in [lo, hi]: mirrored when v + d leaves, clamped if still out.
double Keep(double v, double d, double lo, double hi) {
  if (v + d >= lo && v + d <= hi) return d;
  if (v - d >= lo && v - d <= hi) return -d;
  return std::clamp(v + d, lo, hi) - v;
}
}  // namespace

CollectPlan::CollectPlan(StepLimits limits, CaptureBox box, double offset_min_m, double offset_max_m, uint64_t seed)
    : limits_(limits), box_(box), offset_min_m_(offset_min_m), offset_max_m_(offset_max_m), rng_(seed) {
  if (!FiniteNonNegative(limits.dx_min_m) || !FiniteNonNegative(limits.dx_max_m) ||
      !FiniteNonNegative(limits.dz_max_m) || !FiniteNonNegative(limits.dtheta_max_rad)) {
    throw std::invalid_argument("step limits must be finite and >= 0");
  }
  if (limits.dx_min_m > limits.dx_max_m) throw std::invalid_argument("dx_min must be <= dx_max");
  if (!std::isfinite(offset_min_m) || !std::isfinite(offset_max_m) || offset_min_m > offset_max_m) {
    throw std::invalid_argument("offset range must be finite with min <= max");
  }
  if (!(box.x_min_m <= box.x_max_m && box.z_min_m <= box.z_max_m && box.theta_min_rad <= box.theta_max_rad)) {
    throw std::invalid_argument("capture box must have min <= max on every axis");
  }
}

BucketPose CollectPlan::ApproachTarget(double rock_x_m, double rock_length_m, double z_m) {
  std::uniform_real_distribution<double> off(offset_min_m_, offset_max_m_);
  BucketPose p;
  p.x_m = std::clamp(rock_x_m - 0.5 * rock_length_m - kCaptureToEdgeM - off(rng_), box_.x_min_m, box_.x_max_m);
  p.z_m = std::clamp(z_m, box_.z_min_m, box_.z_max_m);
  p.theta_rad = std::clamp(0.0, box_.theta_min_rad, box_.theta_max_rad);
  return p;
}

Increment CollectPlan::NextIncrement(const BucketPose& pose) {
  std::uniform_real_distribution<double> ux(limits_.dx_min_m, limits_.dx_max_m);
  std::uniform_real_distribution<double> uz(-limits_.dz_max_m, limits_.dz_max_m);
  std::uniform_real_distribution<double> ut(-limits_.dtheta_max_rad, limits_.dtheta_max_rad);
  Increment u{ux(rng_), uz(rng_), ut(rng_)};
  // Forward only: no mirroring in x, just what room is left.
  u.dx_m = std::clamp(u.dx_m, std::min(0.0, box_.x_max_m - pose.x_m), std::max(0.0, box_.x_max_m - pose.x_m));
  u.dz_m = Keep(pose.z_m, u.dz_m, box_.z_min_m, box_.z_max_m);
  u.dtheta_rad = Keep(pose.theta_rad, u.dtheta_rad, box_.theta_min_rad, box_.theta_max_rad);
  return u;
}

std::vector<double> ParseNumberList(const std::string& text, std::size_t count, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      const double v = std::stod(item, &used);
      if (used != item.size() || !std::isfinite(v)) throw std::invalid_argument(item);
      out.push_back(v);
    } catch (const std::exception&) {
      throw std::invalid_argument(what + ": '" + item + "' is not a number");
    }
  }
  if (out.size() != count) {
    throw std::invalid_argument(what + ": expected " + std::to_string(count) + " comma-separated numbers, got '" +
                                text + "'");
  }
  return out;
}

}  // namespace rockex::cli
