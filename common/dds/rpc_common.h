// What the rpc client (dds/rpc_client.h) and server (dds/rpc_server.h)
// share: options, the outcome of a call, and the role-tagged USER_DATA by
// which each side finds the other.
//
// Correlation is (client_id, seq) carried in the data; client_id is the @key
// of both types, so keep-last history is per client and one client's burst
// cannot push out another's. Replies reach only the asking client: its reply
// reader filters on its own client_id. Endpoints carry their role and id in
// USER_DATA ("rockex-rpc server <id>", "rockex-rpc client <hex id>"), which
// is how a client knows which servers are live and matched on both paths
// before its first call, and how a server knows a client's reply reader is
// matched before it answers (a reply written before the match is lost).
//
// Request types have members client_id, seq, target_server; reply types have
// client_id, seq, server_id, status, error; status is RPC_OK, an RPC_*
// code of the rpc layer (idl/rpc_status.idl) or the service's own.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "dds/sample.h"
#include "dds/types.h"

namespace rockex::dds {

struct RpcOptions {
  int32_t history_depth = 256;  // max calls in flight per client
  // How long a server waits for a new client's reply reader to match before
  // answering anyway (the reply may then be lost; the client times out).
  std::chrono::milliseconds match_timeout{2000};
  // Server side: kListener runs the handler on Cyclone's receive thread (no
  // thread hop: lowest latency, for handlers of microseconds to a few ms);
  // kThread runs it on the server's own thread (long handlers do not hold up
  // the participant's other traffic).
  enum class Dispatch { kListener, kThread };
  Dispatch dispatch = Dispatch::kListener;
  // Client side: how long Wait spins before sleeping (0: never spins).
  std::chrono::microseconds spin{100};
  // Server side: how many handlers run at once. 1 serves on the dispatch
  // thread itself; more hands requests to a pool of that many threads (the
  // handler must then be thread-safe), in arrival order.
  unsigned workers = 1;
  // With workers > 1: requests waiting for a worker beyond this many are
  // answered at once with an error ("server busy") instead of queueing
  // behind work their clients will have given up on.
  std::size_t max_queued = 1024;
};

// kBusy: the server had too many requests queued and did not look at this
// one (another replica may take it); kServerError: it looked and refused.
enum class RpcStatus { kOk, kTimeout, kNoServer, kServerError, kBusy };
const char* ToString(RpcStatus s);

template <class Rep>
struct RpcResult {
  RpcStatus status = RpcStatus::kTimeout;
  Owned<Rep> reply;             // valid when status is kOk or kServerError
  std::string error;            // why, when not kOk
  std::string server_id;        // who answered (or was asked)
  std::chrono::nanoseconds round_trip{0};
  bool ok() const { return status == RpcStatus::kOk; }
};

namespace rpc_detail {
std::string ServerUserData(const std::string& server_id);
std::string ClientUserData(uint64_t client_id);
uint64_t NewClientId();
// Ids of remote endpoints matched with `entity` whose USER_DATA says `role`
// ("server" or "client").
std::set<std::string> MatchedIds(dds_entity_t entity, bool is_writer, const std::string& role);
std::string ClientIdText(uint64_t client_id);
}  // namespace rpc_detail

}  // namespace rockex::dds
