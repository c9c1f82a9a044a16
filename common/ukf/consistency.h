// Filter consistency checks (Bar-Shalom, Li & Kirubarajan, "Estimation with
// Applications to Tracking and Navigation", sec. 5.4): the normalised
// innovation squared of a consistent filter, NIS_k = nu_k^T S_k^-1 nu_k, is
// chi-square with m = dim(z) degrees of freedom, so the average of K
// independent samples, ANIS = (1/K) sum_k NIS_k, satisfies
//   K * ANIS ~ chi2(m K),
// and its two-sided (1 - a) acceptance region is
//   [chi2inv(a/2, m K) / K, chi2inv(1 - a/2, m K) / K].
// (Samples of one run are treated as independent, as the test assumes.)
#pragma once

#include <span>

namespace rockex::ukf {

// Regularised lower incomplete gamma P(a, x) = gamma(a, x) / Gamma(a), the
// chi-square CDF being P(dof/2, x/2). Throws std::invalid_argument unless
// a > 0, x >= 0, both finite. Accurate to ~1e-12 (series for x < a + 1,
// Lentz continued fraction otherwise).
double RegularizedGammaP(double a, double x);

// Chi-square quantile: the x with P(dof/2, x/2) = p. Throws
// std::invalid_argument unless 0 < p < 1 and dof > 0 (finite). Solved by
// bracketing and bisection to a relative 1e-12.
double ChiSquareQuantile(double p, double dof);

struct NisConsistency {
  long samples = 0;              // K (finite, non-negative NIS values used)
  int measurement_dim = 0;       // m
  double average_nis = 0.0;      // ANIS
  double lower = 0.0, upper = 0.0;  // acceptance region of ANIS
  bool within = false;           // lower <= ANIS <= upper
};

// The time-averaged NIS test above with confidence 1 - a (0.95: the 95 %
// bounds). Non-finite or negative entries of `nis` are skipped (a step
// without an update carries no NIS). Throws std::invalid_argument when
// measurement_dim < 1, confidence outside (0, 1) or no usable sample.
NisConsistency AverageNisTest(std::span<const double> nis, int measurement_dim, double confidence = 0.95);

}  // namespace rockex::ukf
