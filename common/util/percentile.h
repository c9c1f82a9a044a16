// The nearest-rank quantile of a sample: latency figures of the `rockex
// bench*` commands and the NIS shape of a filter (ukf/consistency.h).
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

namespace rockex::util {

// The p-quantile (p in [0, 1]) of v by nearest rank; 0 for an empty v.
inline double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(p * (v.size() - 1) + 0.5))];
}

}  // namespace rockex::util
