#include "estimator/filter_options.h"

#include "util/cli.h"

namespace rockex::estimator {

void AddFilterOptions(CLI::App& app, EstimatorConfig& c) {
  app.add_option("--initial-length-m", c.initial_length_m, "lambda_r prior mean (m)")->capture_default_str();
  app.add_option("--initial-length-var", c.initial_length_variance, "lambda_r prior variance (m^2)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--min-length-m", c.ukf.transition.min_length_m, "lambda_r range (m)")->capture_default_str();
  app.add_option("--max-length-m", c.ukf.transition.max_length_m, "lambda_r range (m)")->capture_default_str();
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
  app.add_option("--model-max-dl-m", c.model_max_dl_m, "steps longer than this bypass the GP (re-anchor)")
      ->check(util::Positive())
      ->capture_default_str();
  app.add_option("--body-id", c.body_id, "RockPose body id to track (-1: any)")->capture_default_str();
}

}  // namespace rockex::estimator
