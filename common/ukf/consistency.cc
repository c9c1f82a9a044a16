// Chi-square quantiles and the averaged-NIS consistency test.
#include "ukf/consistency.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

#include "util/percentile.h"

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

NisBootstrap BootstrapAverageNis(const std::vector<std::vector<double>>& runs, int measurement_dim, double confidence,
                                 int resamples, uint64_t seed) {
  if (measurement_dim < 1) throw std::invalid_argument("BootstrapAverageNis: measurement_dim must be >= 1");
  if (!(confidence > 0.0 && confidence < 1.0)) throw std::invalid_argument("BootstrapAverageNis: confidence in (0, 1)");
  if (resamples < 100) throw std::invalid_argument("BootstrapAverageNis: at least 100 resamples");
  // Each run reduces to (sum, count): a resample's average is a ratio of sums.
  std::vector<double> sums;
  std::vector<long> counts;
  NisBootstrap r;
  double total = 0.0;
  for (const auto& run : runs) {
    double sum = 0.0;
    long n = 0;
    for (double v : run) {
      if (!std::isfinite(v) || v < 0.0) continue;
      sum += v;
      ++n;
    }
    if (n == 0) continue;
    sums.push_back(sum);
    counts.push_back(n);
    total += sum;
    r.samples += n;
  }
  r.runs = static_cast<long>(sums.size());
  if (r.runs < 2) throw std::invalid_argument("BootstrapAverageNis: need at least 2 runs with a usable NIS");
  r.average_nis = total / static_cast<double>(r.samples);
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<std::size_t> pick(0, sums.size() - 1);
  std::vector<double> averages(static_cast<std::size_t>(resamples));
  double mean = 0.0;
  for (double& a : averages) {
    double sum = 0.0;
    long n = 0;
    for (std::size_t i = 0; i < sums.size(); ++i) {
      const std::size_t j = pick(rng);
      sum += sums[j];
      n += counts[j];
    }
    a = sum / static_cast<double>(n);
    mean += a;
  }
  mean /= static_cast<double>(resamples);
  double ss = 0.0;
  for (double a : averages) ss += (a - mean) * (a - mean);
  r.sd = std::sqrt(ss / static_cast<double>(resamples - 1));
  std::sort(averages.begin(), averages.end());
  const auto at = [&](double q) {  // linear interpolation between order statistics
    const double pos = q * static_cast<double>(resamples - 1);
    const std::size_t lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, averages.size() - 1);
    return averages[lo] + (pos - static_cast<double>(lo)) * (averages[hi] - averages[lo]);
  };
  const double a = 1.0 - confidence;
  r.lower = at(0.5 * a);
  r.upper = at(1.0 - 0.5 * a);
  const double m = static_cast<double>(measurement_dim);
  r.contains_dim = r.lower <= m && m <= r.upper;
  return r;
}

}  // namespace rockex::ukf

namespace rockex::ukf {

NisShape ShapeOfNis(std::span<const double> nis, int measurement_dim) {
  if (measurement_dim < 1) throw std::invalid_argument("ShapeOfNis: measurement_dim < 1");
  std::vector<double> v;
  for (double x : nis) {
    if (std::isfinite(x) && x >= 0.0) v.push_back(x);
  }
  NisShape s;
  s.samples = static_cast<long>(v.size());
  s.chi2_median = ChiSquareQuantile(0.5, measurement_dim);
  if (v.empty()) return s;
  const double n = static_cast<double>(v.size());
  s.median = util::Percentile(v, 0.5);
  const double q95 = ChiSquareQuantile(0.95, measurement_dim), q9999 = ChiSquareQuantile(0.9999, measurement_dim);
  s.above_95 = static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x > q95; })) / n;
  s.above_9999 = static_cast<double>(std::count_if(v.begin(), v.end(), [&](double x) { return x > q9999; })) / n;
  std::sort(v.begin(), v.end(), std::greater<>());
  const std::size_t top = std::max<std::size_t>(1, v.size() / 100);
  const double total = std::accumulate(v.begin(), v.end(), 0.0);
  if (total > 0.0) s.top_percent_share = std::accumulate(v.begin(), v.begin() + static_cast<long>(top), 0.0) / total;
  return s;
}

}  // namespace rockex::ukf
