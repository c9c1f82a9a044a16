// Chi-square quantiles and the averaged-NIS consistency test.
#include "ukf/consistency.h"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace rockex::ukf {

double RegularizedGammaP(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0) || !std::isfinite(a) || !std::isfinite(x)) {
    throw std::invalid_argument("RegularizedGammaP: need a > 0 and x >= 0, finite");
  }
  if (x == 0.0) return 0.0;
  const double log_prefactor = -x + a * std::log(x) - std::lgamma(a);
  if (x < a + 1.0) {
    // Series: P = e^-x x^a / Gamma(a + 1) * sum_n x^n / ((a+1)...(a+n)).
    double term = 1.0 / a, sum = term;
    for (int n = 1; n < 100000; ++n) {
      term *= x / (a + n);
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return std::min(1.0, sum * std::exp(log_prefactor));
  }
  // Continued fraction for Q = 1 - P (modified Lentz).
  constexpr double kTiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1.0) < 1e-16) break;
  }
  return std::max(0.0, 1.0 - std::exp(log_prefactor) * h);
}

double ChiSquareQuantile(double p, double dof) {
  if (!(p > 0.0 && p < 1.0) || !(dof > 0.0) || !std::isfinite(dof)) {
    throw std::invalid_argument("ChiSquareQuantile: need 0 < p < 1 and dof > 0");
  }
  auto cdf = [&](double x) { return RegularizedGammaP(0.5 * dof, 0.5 * x); };
  double lo = 0.0, hi = std::max(1.0, dof);
  while (cdf(hi) < p) hi *= 2.0;
  for (int i = 0; i < 400 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (cdf(mid) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

NisConsistency AverageNisTest(std::span<const double> nis, int measurement_dim, double confidence) {
  if (measurement_dim < 1) throw std::invalid_argument("AverageNisTest: measurement_dim must be >= 1");
  if (!(confidence > 0.0 && confidence < 1.0)) throw std::invalid_argument("AverageNisTest: confidence in (0, 1)");
  NisConsistency r;
  r.measurement_dim = measurement_dim;
  double sum = 0.0;
  for (double v : nis) {
    if (!std::isfinite(v) || v < 0.0) continue;
    sum += v;
    ++r.samples;
  }
  if (r.samples == 0) throw std::invalid_argument("AverageNisTest: no usable NIS sample");
  const double k = static_cast<double>(r.samples);
  const double dof = measurement_dim * k;
  const double a = 1.0 - confidence;
  r.average_nis = sum / k;
  r.lower = ChiSquareQuantile(0.5 * a, dof) / k;
  r.upper = ChiSquareQuantile(1.0 - 0.5 * a, dof) / k;
  r.within = r.average_nis >= r.lower && r.average_nis <= r.upper;
  return r;
}

}  // namespace rockex::ukf
