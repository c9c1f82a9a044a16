// The estimator's filter settings as command-line options, one definition
// for the service (rockex-estimator) and its offline runs (`rockex
// estimate`, `rockex lambda-study`), so that a filter tuned offline is the
// filter the service runs with the same flags.
#pragma once

#include <CLI/CLI.hpp>

#include "estimator/estimator_core.h"
#include "gp/model_file.h"

namespace rockex::estimator {

// Adds --initial-length-m, --initial-length-var, --min-length-m,
// --max-length-m, --meas-var-xz, --meas-var-theta, --process-noise-scale,
// --theta-b-var, --pose-tolerance-s, --model-max-dl-m,
// --dl-extrapolation-m and --body-id,
// writing into `config` (which must outlive parsing; its values are the
// defaults shown). --min-length-m, --max-length-m and --model-max-dl-m set
// config.limits: given, each narrows the model's domain; not given, the
// model's own range applies (EstimatorCore::SetModelDomain).
void AddFilterOptions(CLI::App& app, EstimatorConfig& config);

// Sets config.model_domain from a model file's training ranges
// (gp::LoadedModel input_min/max): the domain of offline runs and of the
// service with --local-model. Throws std::invalid_argument (naming the
// model) when they give no usable domain (ModelDomainOf).
void SetModelFileDomain(EstimatorConfig& config, const gp::LoadedModel& model);

}  // namespace rockex::estimator
