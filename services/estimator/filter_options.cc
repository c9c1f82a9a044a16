// The estimator's filter settings as command-line options (filter_options.h).
#include "estimator/filter_options.h"

#include <stdexcept>

#include "util/cli.h"

namespace rockex::estimator {

void AddFilterOptions(CLI::App& app, EstimatorConfig& c) {
  app.add_option("--initial-length-m", c.initial_length_m, "lambda_r prior mean (m)")->capture_default_str();
  app.add_option("--initial-length-var", c.initial_length_variance, "lambda_r prior variance (m^2)")
      ->check(util::Positive())
      ->capture_default_str();
  // The domain comes from the model (ModelStatus, or the model file
  // offline); these only narrow it (estimator_core.h, ModelDomain).
  DomainLimits& l = c.limits;
  app.add_option_function<double>(
         "--min-length-m", [&l](double v) { l.min_length_m = v; },
         "raise the lambda_r range's minimum above the model's (m; default: the model's training range)")
      ->check(util::Positive());
  app.add_option_function<double>(
         "--max-length-m", [&l](double v) { l.max_length_m = v; },
         "lower the lambda_r range's maximum below the model's (m; default: the model's training range)")
      ->check(util::Positive());
  Eigen::Vector3d& r = c.ukf.measurement_variance;
  app.add_option_function<double>(
         "--meas-var-xz", [&r](double v) { r(0) = r(1) = v; }, "mocap position variance R (m^2)")
      ->check(util::Positive())
      ->default_str(CLI::detail::to_string(r(0)));
  app.add_option_function<double>(
         "--meas-var-theta", [&r](double v) { r(2) = v; }, "mocap angle variance R (rad^2)")
      ->check(util::Positive())
      ->default_str(CLI::detail::to_string(r(2)));
  app.add_option("--process-noise-scale", c.ukf.transition.variance_scale,
                 "factor on the GP variance in Q (1: eq. 17; `rockex lambda-study --tune-noise-scale` fits it)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--theta-b-var", c.theta_b_variance, "bucket angle variance (rad^2)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--pose-tolerance-s", c.pose_tolerance_s, "step-end pose within +- this of the step's end (s)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option_function<double>(
         "--model-max-dl-m", [&l](double v) { l.max_dl_m = v; },
         "steps longer than this bypass the GP (re-anchor), if shorter than the default: the model's longest "
         "trained dL_b + --dl-extrapolation-m (m)")
      ->check(util::Positive());
  app.add_option("--dl-extrapolation-m", c.dl_extrapolation_m,
                 "steps up to the model's longest trained dL_b plus this go through the GP (m)")
      ->check(util::NonNegative())
      ->capture_default_str();
  app.add_option("--body-id", c.body_id, "RockPose body id to track (-1: any)")->capture_default_str();
}

void SetModelFileDomain(EstimatorConfig& config, const gp::LoadedModel& model) {
  std::string error;
  config.model_domain = ModelDomainOf({model.input_min.data(), static_cast<std::size_t>(model.input_min.size())},
                                      {model.input_max.data(), static_cast<std::size_t>(model.input_max.size())},
                                      error);
  if (!config.model_domain) throw std::invalid_argument("model " + model.file_hash + ": " + error);
}

}  // namespace rockex::estimator
