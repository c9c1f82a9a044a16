// Bracketing and Illinois regula falsi for the consistent process-noise scale.
#include "ukf/noise_scale_tuning.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace rockex::ukf {

NoiseScaleResult TuneNoiseScale(const std::function<double(double scale)>& average_nis,
                                const NoiseScaleSearch& search) {
  const NoiseScaleSearch& s = search;
  if (!(s.min_scale > 0.0) || !(s.max_scale >= s.min_scale) || !std::isfinite(s.max_scale) ||
      !(s.start_scale >= s.min_scale && s.start_scale <= s.max_scale) || !(s.bracket_factor > 1.0) ||
      !std::isfinite(s.bracket_factor) || !(s.target_average_nis > 0.0) || !std::isfinite(s.target_average_nis) ||
      !(s.relative_tolerance > 0.0) || s.max_iterations < 0) {
    throw std::invalid_argument("TuneNoiseScale: bad search parameters");
  }
  NoiseScaleResult r;
  double best_abs = std::numeric_limits<double>::infinity();
  auto f = [&](double log_scale) {  // log(ANIS / target)
    const double scale = std::exp(log_scale);
    const double a = average_nis(scale);
    if (!(a > 0.0) || !std::isfinite(a)) throw std::domain_error("TuneNoiseScale: an average NIS that is not > 0");
    const double fx = std::log(a / s.target_average_nis);
    if (std::abs(fx) < best_abs) {
      best_abs = std::abs(fx);
      r.scale = scale;
      r.average_nis = a;
      r.best_evaluation = r.evaluations;
    }
    ++r.evaluations;
    return fx;
  };
  const double tol = std::log(1.0 + s.relative_tolerance);
  const double lo = std::log(s.min_scale), hi = std::log(s.max_scale);
  double x0 = std::log(s.start_scale), f0 = f(x0);
  if (std::abs(f0) < tol) {
    r.bracketed = r.converged = true;
    return r;
  }
  // Bracket: step from the start in the direction that lowers |f|.
  const double step = (f0 > 0.0 ? 1.0 : -1.0) * std::log(s.bracket_factor);
  double x1 = x0, f1 = f0;
  while (f1 * f0 > 0.0) {
    x0 = x1, f0 = f1;
    x1 = std::clamp(x1 + step, lo, hi);
    if (x1 == x0) {
      r.above = f0 > 0.0;
      return r;
    }
    f1 = f(x1);
    if (std::abs(f1) < tol) {
      r.bracketed = r.converged = true;
      return r;
    }
  }
  r.bracketed = true;
  int side = 0;
  for (int i = 0; i < s.max_iterations; ++i) {
    const double x = (x0 * f1 - x1 * f0) / (f1 - f0);
    const double fx = f(x);
    if (std::abs(fx) < tol) {
      r.converged = true;
      return r;
    }
    if (fx * f1 < 0.0) {
      x0 = x1, f0 = f1;
      side = 0;
    } else {
      if (side == 1) f0 *= 0.5;  // Illinois: the retained end stayed twice, halve its value
      side = 1;
    }
    x1 = x, f1 = fx;
  }
  return r;
}

}  // namespace rockex::ukf
