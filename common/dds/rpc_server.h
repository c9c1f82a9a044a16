// The server side of a typed request/reply (dds/rpc_common.h says how the
// pair of topics works): answers the requests addressed to it (or to any
// server) with a handler, on Cyclone's receive thread, its own thread or a
// pool of workers.
#pragma once

#include <dds/dds.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "dds/endpoint.h"
#include "dds/listener.h"
#include "dds/rpc_common.h"
#include "dds/waitset.h"

namespace rockex::dds {

namespace rpc_detail {

// Waits, before a server's first reply to a client, for that client's reply
// reader to match the server's reply writer (a reply written before the
// match is lost). Safe from several workers: the known set is looked up and
// replaced under a mutex, the wait for a match runs outside it.
class ClientMatchWaiter {
 public:
  ClientMatchWaiter(dds_entity_t reply_writer, std::chrono::milliseconds timeout)
      : writer_(reply_writer), timeout_(timeout) {}
  // Returns once `client_id` is matched or the timeout has passed.
  void EnsureMatched(uint64_t client_id);

 private:
  dds_entity_t writer_;
  std::chrono::milliseconds timeout_;
  std::mutex mutex_;
  std::set<std::string> known_;
};

// "server error: <what>", the error of a reply whose handler threw.
std::string HandlerErrorText(const char* what);
// Why a request was refused unread (RPC_BUSY).
std::string BusyText(std::size_t max_queued);

}  // namespace rpc_detail

// Serves requests addressed to `server_id` (or to any server) once started.
// The handler fills the reply's payload and may set status (RPC_OK unless
// it says otherwise; a handler that throws gives RPC_SERVER_ERROR) and
// error; sequences it fills must be heap-allocated with dds_alloc (Owned
// frees them).
template <class Req, class Rep>
class RpcServer {
 public:
  using Handler = std::function<void(const Req& request, Rep& reply)>;

  RpcServer(const Participant& p, const std::string& partition, std::string server_id, Handler handler,
            RpcOptions options = {})
      : options_(options), server_id_(std::move(server_id)), handler_(std::move(handler)), stop_(p), waitset_(p) {
    Qos rq = profile::RpcRequest(options.history_depth);
    rq.UserData(rpc_detail::ServerUserData(server_id_));
    const std::string me = server_id_;
    reader_.emplace(p, partition, rq, TopicTraits<Req>::kTopic, [me](const Req& r) {
      return r.target_server[0] == '\0' || me == r.target_server;
    });
    Qos wq = profile::RpcReply(options.history_depth);
    wq.UserData(rpc_detail::ServerUserData(server_id_));
    writer_.emplace(p, partition, wq, TopicTraits<Rep>::kTopic);
    clients_.emplace(writer_->get(), options.match_timeout);
    waitset_.Attach(reader_->condition(), 1);
    waitset_.Attach(stop_.get(), 2);
  }
  ~RpcServer() { Stop(); }
  RpcServer(const RpcServer&) = delete;
  RpcServer& operator=(const RpcServer&) = delete;

  void Start() {
    if (options_.workers > 1 && workers_.empty()) {
      stopping_ = false;
      for (unsigned i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { Work(); });
    }
    if (options_.dispatch == RpcOptions::Dispatch::kListener) {
      if (!listener_) {
        listener_ = DataListener(reader_->get(), [this] { Drain(); });
        Drain();  // requests that came before the listener
      }
      return;
    }
    if (!thread_.joinable()) thread_ = std::thread([this] { Loop(); });
  }
  void Stop() {
    listener_.Reset();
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
  uint64_t refused_busy() const { return busy_.load(); }  // answered RPC_BUSY (workers > 1)

 private:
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
    Refuse(*r, rpc_detail::BusyText(options_.max_queued));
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
    reply->status = rockex_RPC_BUSY;
    CopyString(reply->error, why);
    Answer(request, *reply);
  }

  // Addresses `reply` to the caller of `request` and writes it.
  void Answer(const Req& request, Rep& reply) {
    reply.client_id = request.client_id;
    reply.seq = request.seq;
    CopyString(reply.server_id, server_id_);
    clients_->EnsureMatched(request.client_id);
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
    reply->status = rockex_RPC_OK;
    try {
      handler_(request, *reply);
    } catch (const std::exception& e) {
      // A handler must not take the server down: the client gets the reason.
      ++handler_errors_;
      reply->status = rockex_RPC_SERVER_ERROR;
      CopyString(reply->error, rpc_detail::HandlerErrorText(e.what()));
    }
    Answer(request, *reply);
    ++served_;
  }

  RpcOptions options_;
  std::string server_id_;
  Handler handler_;
  std::optional<Reader<Req>> reader_;
  std::optional<Writer<Rep>> writer_;
  std::optional<rpc_detail::ClientMatchWaiter> clients_;
  GuardCondition stop_;
  WaitSet waitset_;
  std::thread thread_;
  std::mutex serve_mutex_;
  std::atomic<bool> stopping_{false};
  std::vector<std::thread> workers_;
  std::mutex queue_mutex_;
  std::condition_variable queue_cv_;
  std::deque<Received<Req>> queue_;
  std::atomic<uint64_t> served_{0}, handler_errors_{0}, busy_{0};
  DataListener listener_;  // last: detached first
};

}  // namespace rockex::dds
