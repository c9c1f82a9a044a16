#include "dds/rpc_server.h"

#include <algorithm>

namespace rockex::dds::rpc_detail {

void ClientMatchWaiter::EnsureMatched(uint64_t client_id) {
  const std::string id = ClientIdText(client_id);
  {
    std::lock_guard lock(mutex_);
    if (known_.count(id) != 0) return;
  }
  const auto deadline = std::chrono::steady_clock::now() + timeout_;
  for (;;) {
    std::set<std::string> matched = MatchedIds(writer_, true, "client");
    const bool found = matched.count(id) != 0;
    {
      std::lock_guard lock(mutex_);
      known_ = std::move(matched);
    }
    if (found) return;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return;
    detail::WaitForMatches(writer_, true, detail::CurrentMatches(writer_, true) + 1,
                           std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(20)));
  }
}

std::string HandlerErrorText(const char* what) { return std::string("server error: ") + what; }

std::string BusyText(std::size_t max_queued) {
  return "server busy: " + std::to_string(max_queued) + " requests already queued";
}

}  // namespace rockex::dds::rpc_detail
