// Typed request/reply over a topic pair (rq/<Service>, rr/<Service>).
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
// client_id, seq, server_id, status, error (see idl/model.idl).
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/endpoint.h"
#include "dds/waitset.h"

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
// The reply status of a request refused unread because the server was busy.
constexpr int32_t kBusyStatus = -503;
}  // namespace rpc_detail

template <class Req, class Rep>
class RpcClient {
 public:
  RpcClient(const Participant& p, const std::string& partition, RpcOptions options = {})
      : participant_(p), options_(options), client_id_(rpc_detail::NewClientId()) {
    Qos wq = profile::RpcRequest(options.history_depth);
    wq.UserData(rpc_detail::ClientUserData(client_id_));
    writer_.emplace(p, partition, wq, TopicTraits<Req>::kTopic);
    Qos rq = profile::RpcReply(options.history_depth);
    rq.UserData(rpc_detail::ClientUserData(client_id_));
    const uint64_t me = client_id_;
    reader_.emplace(p, partition, rq, TopicTraits<Rep>::kTopic,
                    [me](const Rep& r) { return r.client_id == me; });
    listener_ = dds_create_listener(this);
    dds_lset_data_available(listener_, &RpcClient::OnData);
    Check(dds_set_listener(reader_->get(), listener_), "reply listener");
  }
  ~RpcClient() {
    dds_set_listener(reader_->get(), nullptr);
    dds_delete_listener(listener_);
  }
  RpcClient(const RpcClient&) = delete;
  RpcClient& operator=(const RpcClient&) = delete;

  uint64_t client_id() const { return client_id_; }

  // Servers matched on both paths (our request writer and our reply reader).
  std::vector<std::string> Servers() const {
    const auto a = rpc_detail::MatchedIds(writer_->get(), true, "server");
    const auto b = rpc_detail::MatchedIds(reader_->get(), false, "server");
    std::vector<std::string> both;
    for (const auto& id : a) {
      if (b.count(id) != 0) both.push_back(id);
    }
    return both;
  }

  // Waits until a server (any, or `server_id`) is matched on both paths.
  bool WaitForServer(std::chrono::nanoseconds timeout, const std::string& server_id = "") {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    for (;;) {
      const auto s = Servers();
      if (server_id.empty() ? !s.empty() : std::find(s.begin(), s.end(), server_id) != s.end()) return true;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return false;
      // Wake on any match change of either endpoint.
      detail::WaitForMatches(writer_->get(), true, detail::CurrentMatches(writer_->get(), true) + 1,
                             std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(50)));
    }
  }

  // The server calls go to when no target is named: sticks to one live
  // server, moves to another after a timeout.
  std::string PreferredServer() {
    // Never under mutex_: the reply listener takes mutex_ inside Cyclone's
    // delivery path, and the match queries below take Cyclone locks.
    std::lock_guard lock(selection_mutex_);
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
      result.error = p.server.empty() ? "no server answered" : "server '" + p.server + "' did not answer in time";
      if (!p.server.empty()) {
        std::lock_guard sel(selection_mutex_);
        suspect_.insert(p.server);
        if (preferred_ == p.server) preferred_.clear();
      }
      ++timeouts_;
      return result;
    }
    result.round_trip = p.received - p.sent;
    result.reply = std::move(*p.reply);
    result.server_id = result.reply->server_id;
    if (result.reply->status != 0) {
      result.status = result.reply->status == rpc_detail::kBusyStatus ? RpcStatus::kBusy : RpcStatus::kServerError;
      result.error = result.reply->error;
    } else {
      result.status = RpcStatus::kOk;
    }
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

  static void OnData(dds_entity_t, void* arg) { static_cast<RpcClient*>(arg)->Drain(); }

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

  const Participant& participant_;
  RpcOptions options_;
  uint64_t client_id_;
  std::optional<Writer<Req>> writer_;
  std::optional<Reader<Rep>> reader_;
  dds_listener_t* listener_ = nullptr;

  std::mutex mutex_;  // pending_ and next_seq_
  std::condition_variable cv_;
  std::mutex selection_mutex_;  // preferred_ and suspect_
  uint64_t next_seq_ = 0;
  std::map<uint64_t, Pending> pending_;
  std::string preferred_;
  std::set<std::string> suspect_;
  std::atomic<uint64_t> late_{0}, timeouts_{0}, foreign_{0};
  std::atomic<uint64_t> arrivals_{0};
};

// Serves requests addressed to `server_id` (or to any server) on its own
// thread. The handler fills the reply's payload and may set status/error;
// sequences it fills must be heap-allocated with dds_alloc (Owned frees them).
template <class Req, class Rep>
class RpcServer {
 public:
  using Handler = std::function<void(const Req& request, Rep& reply)>;

  RpcServer(const Participant& p, const std::string& partition, std::string server_id, Handler handler,
            RpcOptions options = {})
      : participant_(p), options_(options), server_id_(std::move(server_id)), handler_(std::move(handler)),
        stop_(p), waitset_(p) {
    Qos rq = profile::RpcRequest(options.history_depth);
    rq.UserData(rpc_detail::ServerUserData(server_id_));
    const std::string me = server_id_;
    reader_.emplace(p, partition, rq, TopicTraits<Req>::kTopic, [me](const Req& r) {
      return r.target_server[0] == '\0' || me == r.target_server;
    });
    Qos wq = profile::RpcReply(options.history_depth);
    wq.UserData(rpc_detail::ServerUserData(server_id_));
    writer_.emplace(p, partition, wq, TopicTraits<Rep>::kTopic);
    waitset_.Attach(reader_->condition(), 1);
    waitset_.Attach(stop_.get(), 2);
  }
  ~RpcServer() {
    Stop();
    if (listener_ != nullptr) dds_delete_listener(listener_);
  }
  RpcServer(const RpcServer&) = delete;
  RpcServer& operator=(const RpcServer&) = delete;

  void Start() {
    if (options_.workers > 1 && workers_.empty()) {
      stopping_ = false;
      for (unsigned i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { Work(); });
    }
    if (options_.dispatch == RpcOptions::Dispatch::kListener) {
      if (listener_ == nullptr) {
        listener_ = dds_create_listener(this);
        dds_lset_data_available(listener_, &RpcServer::OnData);
        Check(dds_set_listener(reader_->get(), listener_), "request listener");
        Drain();  // requests that came before the listener
      }
      return;
    }
    if (!thread_.joinable()) thread_ = std::thread([this] { Loop(); });
  }
  void Stop() {
    if (listener_ != nullptr) dds_set_listener(reader_->get(), nullptr);
    if (thread_.joinable()) {
      stopping_ = true;
      stop_.Trigger();
      thread_.join();
    }
    if (!workers_.empty()) {
      {
        std::lock_guard lock(queue_mutex_);
        stopping_ = true;
      }
      queue_cv_.notify_all();
      for (auto& w : workers_) w.join();
      workers_.clear();
    }
  }
  const std::string& server_id() const { return server_id_; }
  uint64_t served() const { return served_.load(); }
  uint64_t handler_errors() const { return handler_errors_.load(); }
  uint64_t refused_busy() const { return busy_.load(); }  // answered "server busy" (workers > 1)

 private:
  static void OnData(dds_entity_t, void* arg) { static_cast<RpcServer*>(arg)->Drain(); }

  void Drain() {
    std::lock_guard lock(serve_mutex_);
    for (;;) {
      auto batch = reader_->Take(8);
      if (batch.empty()) break;
      for (auto& r : batch) {
        if (!r.valid()) continue;
        if (workers_.empty()) {
          Serve(*r);
        } else {
          Enqueue(std::move(r));
        }
      }
    }
  }

  void Enqueue(Received<Req>&& r) {
    {
      std::lock_guard lock(queue_mutex_);
      if (queue_.size() < options_.max_queued) {
        queue_.push_back(std::move(r));
        queue_cv_.notify_one();
        return;
      }
    }
    ++busy_;
    Refuse(*r, "server busy: " + std::to_string(options_.max_queued) + " requests already queued");
  }

  void Work() {
    for (;;) {
      std::optional<Received<Req>> r;
      {
        std::unique_lock lock(queue_mutex_);
        queue_cv_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
        if (stopping_) return;
        r.emplace(std::move(queue_.front()));
        queue_.pop_front();
      }
      Serve(**r);
    }
  }

  void Refuse(const Req& request, const std::string& why) {
    Owned<Rep> reply;
    reply->status = rpc_detail::kBusyStatus;
    CopyString(reply->error, why);
    Answer(request, *reply);
  }

  // Addresses `reply` to the caller of `request` and writes it.
  void Answer(const Req& request, Rep& reply) {
    reply.client_id = request.client_id;
    reply.seq = request.seq;
    CopyString(reply.server_id, server_id_);
    EnsureClientMatched(request.client_id);
    writer_->Write(reply);
  }

  void Loop() {
    while (!stopping_) {
      waitset_.Wait(std::chrono::milliseconds(500));
      if (stopping_) break;
      Drain();
    }
  }

  void Serve(const Req& request) {
    Owned<Rep> reply;
    reply->client_id = request.client_id;
    reply->seq = request.seq;
    CopyString(reply->server_id, server_id_);
    reply->status = 0;
    try {
      handler_(request, *reply);
    } catch (const std::exception& e) {
      // A handler must not take the server down: the client gets the reason.
      ++handler_errors_;
      reply->status = -1;
      CopyString(reply->error, std::string("server error: ") + e.what());
    }
    Answer(request, *reply);
    ++served_;
  }

  // Safe from several workers: the known set is looked up and replaced under
  // its mutex, the wait for a match runs outside it.
  void EnsureClientMatched(uint64_t client_id) {
    const std::string id = rpc_detail::ClientIdText(client_id);
    {
      std::lock_guard lock(clients_mutex_);
      if (known_clients_.count(id) != 0) return;
    }
    const auto deadline = std::chrono::steady_clock::now() + options_.match_timeout;
    for (;;) {
      std::set<std::string> matched = rpc_detail::MatchedIds(writer_->get(), true, "client");
      const bool found = matched.count(id) != 0;
      {
        std::lock_guard lock(clients_mutex_);
        known_clients_ = std::move(matched);
      }
      if (found) return;
      const auto left = deadline - std::chrono::steady_clock::now();
      if (left <= std::chrono::nanoseconds::zero()) return;
      detail::WaitForMatches(writer_->get(), true, detail::CurrentMatches(writer_->get(), true) + 1,
                             std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(20)));
    }
  }

  const Participant& participant_;
  RpcOptions options_;
  std::string server_id_;
  Handler handler_;
  std::optional<Reader<Req>> reader_;
  std::optional<Writer<Rep>> writer_;
  GuardCondition stop_;
  WaitSet waitset_;
  std::thread thread_;
  dds_listener_t* listener_ = nullptr;
  std::mutex serve_mutex_;
  std::atomic<bool> stopping_{false};
  std::mutex clients_mutex_;
  std::set<std::string> known_clients_;
  std::vector<std::thread> workers_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Received<Req>> queue_;
  std::atomic<uint64_t> served_{0}, handler_errors_{0}, busy_{0};
};

}  // namespace rockex::dds
