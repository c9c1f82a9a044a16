// The result of one filter operation: numerical failure is a value the caller
// (a service) acts on, never an assert or an abort.
#pragma once

#include <string>
#include <utility>

namespace rockex::ukf {

enum class FilterError {
  kOk = 0,
  kCholeskyFailed,       // (n + lambda) * covariance is not positive definite
  kInnovationSingular,   // innovation covariance S is not positive definite
  kModelFailed,          // the transition model reported failure (e.g. GP Predict !ok)
  kNonFinite,            // a model returned NaN/Inf, or the result would be non-finite
  kNotInitialized,       // Predict/Update before Initialize
};

struct FilterStatus {
  FilterError code = FilterError::kOk;
  std::string error;  // human-readable reason when !ok()

  bool ok() const { return code == FilterError::kOk; }
  static FilterStatus Ok() { return {}; }
  static FilterStatus Fail(FilterError c, std::string why) { return {c, std::move(why)}; }
};

const char* ToString(FilterError code);

}  // namespace rockex::ukf
