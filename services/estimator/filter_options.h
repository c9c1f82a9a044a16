// The estimator's filter settings as command-line options, one definition
// for the service (rockex-estimator) and its offline runs (`rockex
// estimate`, `rockex lambda-study`), so that a filter tuned offline is the
// filter the service runs with the same flags.
#pragma once

#include <CLI/CLI.hpp>

#include "estimator/estimator_core.h"

namespace rockex::estimator {

// Adds --initial-length-m, --initial-length-var, --min-length-m,
// --max-length-m, --meas-var-xz, --meas-var-theta, --process-noise-scale,
// --theta-b-var,
// --pose-tolerance-s, --model-max-dl-m and --body-id, writing into `config`
// (which must outlive parsing; its values are the defaults shown).
void AddFilterOptions(CLI::App& app, EstimatorConfig& config);

}  // namespace rockex::estimator
