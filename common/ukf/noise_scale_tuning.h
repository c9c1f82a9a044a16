// The process-noise scale at which a filter is consistent on given data:
// the s with ANIS(s) = target (the time-averaged NIS, ukf/consistency.h;
// target = dim(z) for a consistent filter), where s multiplies the GP's
// process noise (GpTransitionOptions::variance_scale). ANIS falls as s
// grows, close to a power law, so the root of
//   f(x) = log(ANIS(e^x) / target),  x = log s,
// is bracketed by steps of a factor `bracket_factor` from the start scale
// (within [min_scale, max_scale]) and found by regula falsi with the
// Illinois modification, to |f| < log(1 + relative_tolerance).
// Each evaluation of ANIS is a run of the filter over the data: the search
// stops at the first evaluation inside the tolerance and keeps the
// evaluated scale closest to the target, so its run need not be repeated.
#pragma once

#include <functional>

namespace rockex::ukf {

struct NoiseScaleSearch {
  double start_scale = 1.0;                   // > 0, inside [min_scale, max_scale]
  double min_scale = 1.0 / 64.0, max_scale = 64.0;  // 0 < min_scale <= max_scale
  double bracket_factor = 4.0;                // > 1
  double target_average_nis = 3.0;            // > 0: dim(z)
  double relative_tolerance = 0.002;          // > 0: |ANIS / target - 1| to within about this
  int max_iterations = 30;                    // regula falsi steps after the bracket, >= 0
};

struct NoiseScaleResult {
  bool bracketed = false;     // false: ANIS stayed on one side of the target over the whole range
  bool above = false;         // when not bracketed: ANIS above the target at every scale tried
  bool converged = false;     // an evaluation within the tolerance
  double scale = 0.0;         // the evaluated scale closest to the target (always set)
  double average_nis = 0.0;   // ANIS at `scale`
  int best_evaluation = 0;    // 0-based index of that evaluation
  int evaluations = 0;        // calls of average_nis
};

// `average_nis(s)` runs the filter at scale s and returns its ANIS, which
// must be > 0 and finite (else std::domain_error); anything it throws
// passes through. Throws std::invalid_argument on a bad `search`.
NoiseScaleResult TuneNoiseScale(const std::function<double(double scale)>& average_nis,
                                const NoiseScaleSearch& search = {});

}  // namespace rockex::ukf
