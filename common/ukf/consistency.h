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

#include <cstdint>
#include <span>
#include <vector>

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

namespace rockex::ukf {

// The spread of the time-averaged NIS estimated from the data themselves: a
// percentile bootstrap over whole runs (trials), each resample drawing as
// many runs as there are, with replacement, and taking the pooled average
// (sum of NIS / number of updates) of the drawn runs. Resampling runs, not
// single updates, keeps the correlation of updates within a run, and makes
// no assumption about the NIS distribution. The chi-square bounds above
// assume every NIS is an independent chi2(m) draw; when the innovations
// have a heavy tail (a rock tumbling at the cutting edge), E[NIS] = m can
// hold while the average spreads far beyond those bounds, and this interval
// shows how far. It tests the mean, not the shape: a filter whose NIS is
// bimodal can still average m.
struct NisBootstrap {
  long runs = 0;                      // runs with at least one usable NIS
  long samples = 0;                   // usable NIS values in them
  double average_nis = 0.0;           // pooled average of all of them
  double lower = 0.0, upper = 0.0;    // percentile interval of the resampled averages
  bool contains_dim = false;          // lower <= m <= upper
  double sd = 0.0;                    // standard deviation of the resampled averages
};

// `runs[i]` holds run i's NIS values (non-finite or negative ones skipped,
// runs left empty ignored). Deterministic for a given `seed`. Throws
// std::invalid_argument when measurement_dim < 1, confidence outside (0, 1),
// resamples < 100 or fewer than 2 usable runs.
NisBootstrap BootstrapAverageNis(const std::vector<std::vector<double>>& runs, int measurement_dim,
                                 double confidence = 0.95, int resamples = 4000, uint64_t seed = 1);

}  // namespace rockex::ukf

namespace rockex::ukf {

// The shape of a NIS sample beside its average: a filter conservative in
// the bulk with a heavy tail (rare huge innovations, a rock tumbling) can
// average m and still be wrong. For chi2(m) the median is
// ChiSquareQuantile(0.5, m), 5 % of the values lie above the 0.95 quantile,
// 0.01 % above the 0.9999 quantile, and the largest 1 % of the values carry
// about 4.5 % of the sum (m = 3).
struct NisShape {
  long samples = 0;                  // finite, non-negative NIS values used
  double median = 0.0;               // nearest-rank median (0 without samples)
  double chi2_median = 0.0;          // ChiSquareQuantile(0.5, m)
  double above_95 = 0.0;             // fraction above the chi2(m) 0.95 quantile
  double above_9999 = 0.0;           // fraction above the chi2(m) 0.9999 quantile
  double top_percent_share = 0.0;    // share of the sum carried by the largest 1 % (at least one value)
};

// Non-finite or negative entries are skipped. Throws std::invalid_argument
// when measurement_dim < 1.
NisShape ShapeOfNis(std::span<const double> nis, int measurement_dim);

}  // namespace rockex::ukf
