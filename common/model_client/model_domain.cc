// Which model's domain applies, from ModelStatus (see model_domain.h).
#include "model_client/model_domain.h"

#include <cmath>

namespace rockex::model_client {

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
  if (!DomainOf(s)) return false;
  servers_[s.server_id] = s;
  return true;
}

std::optional<ModelStatusSample> ModelDomainTracker::NextStatus(const std::string& last_server) {
  auto it = servers_.find(last_server);
  if (it == servers_.end()) it = servers_.begin();
  if (it == servers_.end()) return std::nullopt;
  const std::string key = it->first + "/" + it->second.model_id;
  if (key == applied_) return std::nullopt;
  applied_ = key;
  return it->second;
}

std::optional<control::StateDomain> ModelDomainTracker::Next(const std::string& last_server) {
  const auto s = NextStatus(last_server);
  if (!s) return std::nullopt;
  return DomainOf(*s);
}

}  // namespace rockex::model_client
