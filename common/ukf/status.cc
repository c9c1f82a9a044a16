// Names of filter error codes.
#include "ukf/status.h"

namespace rockex::ukf {

const char* ToString(FilterError code) {
  switch (code) {
    case FilterError::kOk: return "ok";
    case FilterError::kCholeskyFailed: return "cholesky_failed";
    case FilterError::kInnovationSingular: return "innovation_singular";
    case FilterError::kModelFailed: return "model_failed";
    case FilterError::kNonFinite: return "non_finite";
    case FilterError::kNotInitialized: return "not_initialized";
  }
  return "unknown";
}

}  // namespace rockex::ukf
