#include "dds/rpc_common.h"

#include <cinttypes>
#include <cstdio>
#include <random>

#include <unistd.h>

namespace rockex::dds {

const char* ToString(RpcStatus s) {
  switch (s) {
    case RpcStatus::kOk: return "ok";
    case RpcStatus::kTimeout: return "timeout";
    case RpcStatus::kNoServer: return "no server";
    case RpcStatus::kServerError: return "server error";
    case RpcStatus::kBusy: return "server busy";
  }
  return "?";
}

namespace rpc_detail {
namespace {
constexpr const char* kPrefix = "rockex-rpc ";
}

std::string ServerUserData(const std::string& server_id) { return std::string(kPrefix) + "server " + server_id; }

std::string ClientIdText(uint64_t client_id) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, client_id);
  return buf;
}

std::string ClientUserData(uint64_t client_id) { return std::string(kPrefix) + "client " + ClientIdText(client_id); }

uint64_t NewClientId() {
  std::random_device rd;
  uint64_t id = (static_cast<uint64_t>(rd()) << 32) ^ rd() ^ (static_cast<uint64_t>(getpid()) << 16);
  return id == 0 ? 1 : id;
}

std::set<std::string> MatchedIds(dds_entity_t entity, bool is_writer, const std::string& role) {
  std::set<std::string> ids;
  std::vector<dds_instance_handle_t> handles(64);
  dds_return_t n;
  for (;;) {
    n = is_writer ? dds_get_matched_subscriptions(entity, handles.data(), handles.size())
                  : dds_get_matched_publications(entity, handles.data(), handles.size());
    if (n < 0) return ids;
    if (static_cast<std::size_t>(n) <= handles.size()) break;
    handles.resize(static_cast<std::size_t>(n));
  }
  const std::string want = std::string(kPrefix) + role + " ";
  for (dds_return_t i = 0; i < n; ++i) {
    dds_builtintopic_endpoint_t* ep = is_writer ? dds_get_matched_subscription_data(entity, handles[i])
                                                : dds_get_matched_publication_data(entity, handles[i]);
    if (ep == nullptr) continue;
    void* data = nullptr;
    size_t size = 0;
    if (ep->qos != nullptr && dds_qget_userdata(ep->qos, &data, &size) && data != nullptr) {
      std::string ud(static_cast<const char*>(data), size);
      if (ud.rfind(want, 0) == 0) ids.insert(ud.substr(want.size()));
      dds_free(data);
    }
    dds_builtintopic_free_endpoint(ep);
  }
  return ids;
}

}  // namespace rpc_detail
}  // namespace rockex::dds
