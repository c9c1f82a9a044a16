// The optimizer's model domain from ModelStatus (see model_domain.h).
#include "optimizer/model_domain.h"

#include <cmath>

namespace rockex::optimizer {

std::optional<control::StateDomain> DomainOf(const ModelStatusSample& s) {
  control::StateDomain d;
  bool all_zero = true;
  for (int i = 0; i < ukf::kStateDim; ++i) {
    const double lo = s.input_min[static_cast<std::size_t>(i)], hi = s.input_max[static_cast<std::size_t>(i)];
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi >= lo)) return std::nullopt;
    all_zero = all_zero && lo == 0.0 && hi == 0.0;
    d.min(i) = lo;
    d.max(i) = hi;
  }
  if (all_zero) return std::nullopt;
  return d;
}

bool ModelDomainTracker::Offer(const ModelStatusSample& s) {
  if (!s.ready) return true;
  const auto d = DomainOf(s);
  if (!d) return false;
  servers_[s.server_id] = {s.model_id, *d};
  return true;
}

std::optional<control::StateDomain> ModelDomainTracker::Next(const std::string& last_server) {
  auto it = servers_.find(last_server);
  if (it == servers_.end()) it = servers_.begin();
  if (it == servers_.end()) return std::nullopt;
  const std::string key = it->first + "/" + it->second.model_id;
  if (key == applied_) return std::nullopt;
  applied_ = key;
  return it->second.domain;
}

}  // namespace rockex::optimizer
