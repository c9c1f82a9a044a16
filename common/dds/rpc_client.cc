#include "dds/rpc_client.h"

#include <algorithm>

#include "dds/endpoint.h"

namespace rockex::dds::rpc_detail {

void ServerSelector::Bind(dds_entity_t request_writer, dds_entity_t reply_reader) {
  writer_ = request_writer;
  reader_ = reply_reader;
}

std::vector<std::string> ServerSelector::Servers() const {
  const auto a = MatchedIds(writer_, true, "server");
  const auto b = MatchedIds(reader_, false, "server");
  std::vector<std::string> both;
  for (const auto& id : a) {
    if (b.count(id) != 0) both.push_back(id);
  }
  return both;
}

bool ServerSelector::WaitForServer(std::chrono::nanoseconds timeout, const std::string& server_id) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto s = Servers();
    if (server_id.empty() ? !s.empty() : std::find(s.begin(), s.end(), server_id) != s.end()) return true;
    const auto left = deadline - std::chrono::steady_clock::now();
    if (left <= std::chrono::nanoseconds::zero()) return false;
    // Wake on any match change of either endpoint.
    detail::WaitForMatches(writer_, true, detail::CurrentMatches(writer_, true) + 1,
                           std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(50)));
  }
}

std::string ServerSelector::Preferred() {
  std::lock_guard lock(mutex_);
  if (preferred_.empty()) {
    const auto s = Servers();
    for (const auto& id : s) {
      if (suspect_.count(id) == 0) {
        preferred_ = id;
        break;
      }
    }
    if (preferred_.empty() && !s.empty()) {
      suspect_.clear();  // everyone failed once: start over
      preferred_ = s.front();
    }
  }
  return preferred_;
}

void ServerSelector::Suspect(const std::string& server) {
  std::lock_guard lock(mutex_);
  suspect_.insert(server);
  if (preferred_ == server) preferred_.clear();
}

RpcStatus StatusOfReply(int32_t reply_status) {
  if (reply_status == rockex_RPC_OK) return RpcStatus::kOk;
  return reply_status == rockex_RPC_BUSY ? RpcStatus::kBusy : RpcStatus::kServerError;
}

std::string TimeoutText(const std::string& server) {
  return server.empty() ? "no server answered" : "server '" + server + "' did not answer in time";
}

}  // namespace rockex::dds::rpc_detail
