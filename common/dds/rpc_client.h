// The client side of a typed request/reply (dds/rpc_common.h says how the
// pair of topics works): sends a request to one live server, waits for its
// reply, and moves to another server after a timeout.
#pragma once

#include <dds/dds.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "dds/endpoint.h"
#include "dds/listener.h"
#include "dds/rpc_common.h"

namespace rockex::dds {

namespace rpc_detail {

// Which servers a client can call and which one it calls: the servers
// matched on both its request writer and its reply reader, the preferred
// one (sticks until it times out), and those that timed out. Thread-safe.
class ServerSelector {
 public:
  void Bind(dds_entity_t request_writer, dds_entity_t reply_reader);
  // Servers matched on both paths.
  std::vector<std::string> Servers() const;
  // Until a server (any, or `server_id`) is matched on both paths.
  bool WaitForServer(std::chrono::nanoseconds timeout, const std::string& server_id) const;
  // The live server to call when none is named; "" when none is matched.
  std::string Preferred();
  // `server` did not answer in time: prefer another from now on.
  void Suspect(const std::string& server);

 private:
  dds_entity_t writer_ = 0;
  dds_entity_t reader_ = 0;
  // Never taken with the client's pending mutex: the reply listener takes
  // that one inside Cyclone's delivery path, and the match queries take
  // Cyclone locks.
  std::mutex mutex_;
  std::string preferred_;
  std::set<std::string> suspect_;
};

// The RpcStatus of a reply's status member (RPC_OK, RPC_BUSY, anything else).
RpcStatus StatusOfReply(int32_t reply_status);
// Why a call to `server` ("" when none was named) timed out.
std::string TimeoutText(const std::string& server);

}  // namespace rpc_detail

template <class Req, class Rep>
class RpcClient {
 public:
  RpcClient(const Participant& p, const std::string& partition, RpcOptions options = {})
      : options_(options), client_id_(rpc_detail::NewClientId()) {
    Qos wq = profile::RpcRequest(options.history_depth);
    wq.UserData(rpc_detail::ClientUserData(client_id_));
    writer_.emplace(p, partition, wq, TopicTraits<Req>::kTopic);
    Qos rq = profile::RpcReply(options.history_depth);
    rq.UserData(rpc_detail::ClientUserData(client_id_));
    const uint64_t me = client_id_;
    reader_.emplace(p, partition, rq, TopicTraits<Rep>::kTopic,
                    [me](const Rep& r) { return r.client_id == me; });
    selector_.Bind(writer_->get(), reader_->get());
    listener_ = DataListener(reader_->get(), [this] { Drain(); });
  }
  ~RpcClient() { listener_.Reset(); }  // before the members Drain uses go
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;

  uint64_t client_id() const { return client_id_; }

  // Servers matched on both paths (our request writer and our reply reader).
  std::vector<std::string> Servers() const { return selector_.Servers(); }

  // Waits until a server (any, or `server_id`) is matched on both paths.
  bool WaitForServer(std::chrono::nanoseconds timeout, const std::string& server_id = "") {
    return selector_.WaitForServer(timeout, server_id);
  }

  // The server calls go to when no target is named: sticks to one live
  // server, moves to another after a timeout.
  std::string PreferredServer() { return selector_.Preferred(); }

  // Sends `request` (client_id, seq, target_server are filled in) and
  // returns its seq; target "" means PreferredServer(), "*" means any server.
  uint64_t Send(Req& request, const std::string& target = "") {
    const std::string to = target.empty() ? PreferredServer() : (target == "*" ? std::string() : target);
    request.client_id = client_id_;
    uint64_t seq;
    {
      std::lock_guard lock(mutex_);
      seq = ++next_seq_;
      Pending& p = pending_[seq];
      p.sent = std::chrono::steady_clock::now();
      p.server = to;
    }
    request.seq = seq;
    CopyString(request.target_server, to);
    try {
      writer_->Write(request);
    } catch (...) {
      std::lock_guard lock(mutex_);
      pending_.erase(seq);
      throw;
    }
    return seq;
  }

  RpcResult<Rep> Wait(uint64_t seq, std::chrono::nanoseconds timeout) {
    RpcResult<Rep> result;
    std::unique_lock lock(mutex_);
    auto it = pending_.find(seq);
    if (it == pending_.end()) {
      result.status = RpcStatus::kServerError;
      result.error = "unknown sequence number";
      return result;
    }
    // A reply usually comes back within tens of microseconds: spin briefly on
    // the arrival counter (without the lock) before sleeping on the condvar.
    bool got = it->second.reply.has_value();
    if (!got && options_.spin.count() > 0) {
      const auto spin_end = std::chrono::steady_clock::now() + std::min<std::chrono::nanoseconds>(timeout, options_.spin);
      uint64_t seen = arrivals_.load(std::memory_order_acquire);
      lock.unlock();
      while (std::chrono::steady_clock::now() < spin_end) {
        const uint64_t now_seen = arrivals_.load(std::memory_order_acquire);
        if (now_seen != seen) {
          seen = now_seen;
          lock.lock();
          got = it->second.reply.has_value();
          if (got) break;
          lock.unlock();
        }
#if defined(__x86_64__) || defined(__i386__)
        __builtin_ia32_pause();
#endif
      }
      if (!lock.owns_lock()) lock.lock();
    }
    if (!got) got = cv_.wait_for(lock, timeout, [&] { return it->second.reply.has_value(); });
    Pending p = std::move(it->second);
    pending_.erase(it);
    lock.unlock();
    result.server_id = p.server;
    if (!got) {
      result.status = RpcStatus::kTimeout;
      result.error = rpc_detail::TimeoutText(p.server);
      if (!p.server.empty()) selector_.Suspect(p.server);
      ++timeouts_;
      return result;
    }
    result.round_trip = p.received - p.sent;
    result.reply = std::move(*p.reply);
    result.server_id = result.reply->server_id;
    result.status = rpc_detail::StatusOfReply(result.reply->status);
    if (result.status != RpcStatus::kOk) result.error = result.reply->error;
    return result;
  }

  RpcResult<Rep> Call(Req& request, std::chrono::nanoseconds timeout, const std::string& target = "") {
    if (target.empty() && PreferredServer().empty()) {
      RpcResult<Rep> r;
      r.status = RpcStatus::kNoServer;
      r.error = "no server matched";
      return r;
    }
    return Wait(Send(request, target), timeout);
  }

  // Replies that came after their call timed out, or twice.
  uint64_t late_replies() const { return late_.load(); }
  uint64_t timeouts() const { return timeouts_.load(); }
  // Replies for another client that got past the filter (must stay 0).
  uint64_t foreign_replies() const { return foreign_.load(); }

 private:
  struct Pending {
    std::chrono::steady_clock::time_point sent;
    std::chrono::steady_clock::time_point received;
    std::string server;
    std::optional<Owned<Rep>> reply;
  };

  void Drain() {
    for (;;) {
      auto batch = reader_->Take(8);
      if (batch.empty()) return;
      const auto now = std::chrono::steady_clock::now();
      std::lock_guard lock(mutex_);
      for (auto& r : batch) {
        if (!r.valid()) continue;
        if (r->client_id != client_id_) {
          ++foreign_;
          continue;
        }
        auto it = pending_.find(r->seq);
        if (it == pending_.end() || it->second.reply.has_value()) {
          ++late_;
          continue;
        }
        it->second.received = now;
        it->second.reply.emplace(std::move(r.sample));
      }
      arrivals_.fetch_add(1, std::memory_order_release);
      cv_.notify_all();
    }
  }

  RpcOptions options_;
  uint64_t client_id_;
  std::optional<Writer<Req>> writer_;
  std::optional<Reader<Rep>> reader_;
  rpc_detail::ServerSelector selector_;

  std::mutex mutex_;  // pending_ and next_seq_
  std::condition_variable cv_;
  uint64_t next_seq_ = 0;
  std::map<uint64_t, Pending> pending_;
  std::atomic<uint64_t> late_{0}, timeouts_{0}, foreign_{0};
  std::atomic<uint64_t> arrivals_{0};
  DataListener listener_;  // last: detached first
};

}  // namespace rockex::dds
