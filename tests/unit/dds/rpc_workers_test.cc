// The rpc server's worker pool: with `workers` = W, at most W handlers run at
// once and, with enough requests waiting, W do; every request still gets
// its own reply; requests beyond `max_queued` are answered "server busy"
// at once instead of being lost or queued forever. Real DDS in one process.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <map>
#include <thread>

#include "dds/echo_types.h"
#include "dds/rpc_client.h"
#include "dds/rpc_server.h"
#include "process.h"

namespace rockex::dds {
namespace {
using namespace std::chrono_literals;
using EchoClient = RpcClient<rockex_EchoRequest, rockex_EchoReply>;
using EchoServer = RpcServer<rockex_EchoRequest, rockex_EchoReply>;

int Domain() { return test::TestDomain(); }  // tests/integration/support: locked, never shared

// Counts handlers running at once; each holds for `hold`.
struct Concurrency {
  std::atomic<int> now{0}, peak{0}, calls{0};
  std::chrono::milliseconds hold{40};
  void Handle(const rockex_EchoRequest& rq, rockex_EchoReply& rp) {
    const int n = ++now;
    int p = peak.load();
    while (n > p && !peak.compare_exchange_weak(p, n)) {
    }
    std::this_thread::sleep_for(hold);
    rp.value = rq.value * 2;
    ++calls;
    --now;
  }
};

struct Outcome {
  int ok = 0, busy = 0, other = 0;
  std::map<int64_t, int64_t> values;  // request value -> reply value
};

// `clients` clients, each sending `per_client` requests at once, then waiting.
Outcome Burst(const Participant& p, const std::string& part, int clients, int per_client) {
  std::vector<std::unique_ptr<EchoClient>> cs;
  for (int c = 0; c < clients; ++c) cs.push_back(std::make_unique<EchoClient>(p, part));
  for (auto& c : cs) EXPECT_TRUE(c->WaitForServer(10s));
  std::vector<std::vector<std::pair<int64_t, uint64_t>>> sent(cs.size());
  for (std::size_t c = 0; c < cs.size(); ++c) {
    for (int k = 0; k < per_client; ++k) {
      Owned<rockex_EchoRequest> rq;
      rq->value = static_cast<int64_t>(c * 1000 + static_cast<std::size_t>(k));
      sent[c].push_back({rq->value, cs[c]->Send(*rq)});
    }
  }
  Outcome o;
  for (std::size_t c = 0; c < cs.size(); ++c) {
    for (const auto& [value, seq] : sent[c]) {
      auto r = cs[c]->Wait(seq, 30s);
      if (r.ok()) {
        ++o.ok;
        o.values[value] = r.reply->value;
      } else if (r.status == RpcStatus::kBusy && r.error.find("server busy") != std::string::npos) {
        ++o.busy;
      } else {
        ++o.other;
        ADD_FAILURE() << ToString(r.status) << ": " << r.error;
      }
    }
  }
  return o;
}

RpcOptions Pool(RpcOptions::Dispatch dispatch, unsigned workers, std::size_t max_queued = 1024) {
  RpcOptions o;
  o.dispatch = dispatch;
  o.workers = workers;
  o.max_queued = max_queued;
  return o;
}

// A started server on `part` whose handler is `h`.
std::unique_ptr<EchoServer> Serving(const Participant& p, const std::string& part, Concurrency& h, RpcOptions opts) {
  auto server = std::make_unique<EchoServer>(p, part, part, [&h](const auto& rq, auto& rp) { h.Handle(rq, rp); }, opts);
  server->Start();
  return server;
}

TEST(RpcWorkers, TwoWorkersRunTwoHandlersAtOnceAndAnswerEveryRequest) {
  Participant p(Domain());
  Concurrency h;
  auto server = Serving(p, "rpc/workers2", h, Pool(RpcOptions::Dispatch::kListener, 2));
  const Outcome o = Burst(p, "rpc/workers2", 3, 8);
  EXPECT_EQ(o.ok, 24);
  EXPECT_EQ(o.busy, 0);
  EXPECT_EQ(h.calls.load(), 24);
  EXPECT_EQ(h.peak.load(), 2) << "24 requests waiting, 2 workers";
  for (const auto& [v, r] : o.values) EXPECT_EQ(r, 2 * v) << "reply to " << v;
  server->Stop();
}

TEST(RpcWorkers, OneWorkerServesOneAtATime) {
  Participant p(Domain());
  Concurrency h;
  auto server = Serving(p, "rpc/workers1", h, Pool(RpcOptions::Dispatch::kThread, 1));
  const Outcome o = Burst(p, "rpc/workers1", 2, 5);
  EXPECT_EQ(o.ok, 10);
  EXPECT_EQ(h.peak.load(), 1);
  server->Stop();
}

TEST(RpcWorkers, BeyondTheQueueLimitRequestsAreAnsweredBusyNotLost) {
  Participant p(Domain());
  Concurrency h;
  h.hold = 150ms;
  auto server = Serving(p, "rpc/busy", h, Pool(RpcOptions::Dispatch::kThread, 2, 2));
  const Outcome o = Burst(p, "rpc/busy", 1, 12);
  // Every request got an answer: served or refused as busy, none timed out.
  EXPECT_EQ(o.ok + o.busy, 12);
  EXPECT_EQ(o.other, 0);
  EXPECT_GT(o.busy, 0) << "12 requests at once, 2 workers and 2 queue places";
  EXPECT_GE(o.ok, 2);
  EXPECT_EQ(server->refused_busy(), static_cast<uint64_t>(o.busy));
  EXPECT_EQ(h.calls.load(), o.ok);
  server->Stop();
}

TEST(RpcWorkers, StopWithRequestsQueuedReturns) {
  Participant p(Domain());
  Concurrency h;
  h.hold = 100ms;
  auto server = Serving(p, "rpc/stop", h, Pool(RpcOptions::Dispatch::kListener, 2));
  EchoClient c(p, "rpc/stop");
  ASSERT_TRUE(c.WaitForServer(10s));
  for (int k = 0; k < 10; ++k) {
    Owned<rockex_EchoRequest> rq;
    rq->value = k;
    c.Send(*rq);
  }
  std::this_thread::sleep_for(50ms);
  server->Stop();  // joins the workers mid-queue
  server.reset();
  EXPECT_LT(h.calls.load(), 10);
}

}  // namespace
}  // namespace rockex::dds
