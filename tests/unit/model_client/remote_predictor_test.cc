// RemotePredictor's failover between model-server replicas, in one process
// on real DDS: a replica that does not answer in time (dead or stuck) or
// answers "server busy" costs the call part of its time budget, and the
// other replica answers it within the same call; a server that refuses a
// request (bad input) is not retried; a pinned server is never left.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <thread>

#include "dds/rpc_server.h"
#include "model_client/remote_predictor.h"
#include "process.h"

namespace rockex::model_client {
namespace {
using namespace std::chrono_literals;
using Server = dds::RpcServer<rockex_PredictRequest, rockex_PredictReply>;

int Domain() { return test::TestDomain(); }  // tests/integration/support: locked, never shared

void Fill(dds_sequence_double& seq, std::size_t n, double v) {
  seq._buffer = static_cast<double*>(dds_alloc(sizeof(double) * (n == 0 ? 1 : n)));
  seq._length = seq._maximum = static_cast<uint32_t>(n);
  seq._release = true;
  for (std::size_t i = 0; i < n; ++i) seq._buffer[i] = v;
}

// Answers every request with mean `mean` and variance 1 (gradients 0).
void Answer(const rockex_PredictRequest& rq, rockex_PredictReply& rp, double mean) {
  const std::size_t n = rq.n_points;
  rp.n_points = rq.n_points;
  Fill(rp.mean, n * 3, mean);
  Fill(rp.variance, n * 3, 1.0);
  if (rq.want_gradient) {
    Fill(rp.mean_gradient, n * 24, 0.0);
    Fill(rp.variance_gradient, n * 24, 0.0);
  }
}

struct Replicas {
  explicit Replicas(const dds::Participant& p, dds::RpcOptions bad_opts,
                    std::function<void(const rockex_PredictRequest&, rockex_PredictReply&)> bad)
      : good(p, dds::kModelPartition, "good",
             [this](const auto& rq, auto& rp) {
               ++good_calls;
               Answer(rq, rp, 2.0);
             }),
        bad(p, dds::kModelPartition, "bad",
            [this, bad](const auto& rq, auto& rp) {
              ++bad_calls;
              bad(rq, rp);
            },
            bad_opts) {
    good.Start();
    this->bad.Start();
  }
  std::atomic<int> good_calls{0}, bad_calls{0};
  Server good, bad;
};

Eigen::MatrixXd Inputs() { return Eigen::MatrixXd::Constant(3, 8, 0.1); }

// Waits until the predictor's own client is matched with both replicas.
void WaitForBoth(RemotePredictor& r) {
  for (int i = 0; i < 1000 && r.Servers().size() < 2; ++i) std::this_thread::sleep_for(10ms);
  ASSERT_EQ(r.Servers().size(), 2u);
}

TEST(RemotePredictorFailover, AStuckReplicaCostsHalfTheBudgetAndTheOtherAnswers) {
  dds::Participant p(Domain());
  std::atomic<bool> release{false};
  dds::RpcOptions stuck;
  stuck.dispatch = dds::RpcOptions::Dispatch::kThread;
  Replicas rs(p, stuck, [&](const auto& rq, auto& rp) {
    for (int i = 0; i < 300 && !release; ++i) std::this_thread::sleep_for(10ms);  // "dead" for 3 s
    Answer(rq, rp, -1.0);
  });
  RemotePredictor r(p, {std::chrono::milliseconds(800), "", true, 0.5});
  WaitForBoth(r);
  for (int k = 0; k < 4; ++k) {
    gp::BatchPrediction out;
    const auto st = r.Predict(Inputs(), k % 2 == 1, out);
    ASSERT_TRUE(st.ok) << "call " << k << ": " << st.error;
    EXPECT_EQ(out.mean(0, 0), 2.0) << "answered by the good replica";
    EXPECT_EQ(r.last_server(), "good");
  }
  release = true;
  EXPECT_GE(rs.bad_calls.load(), 1) << "the first call goes to 'bad' (servers are taken in order)";
  // Each call the stuck replica got was failed over, not lost.
  EXPECT_EQ(r.failovers(), static_cast<uint64_t>(rs.bad_calls.load()));
  EXPECT_EQ(rs.good_calls.load(), 4);
}

TEST(RemotePredictorFailover, ABusyReplicaIsFailedOverAtOnce) {
  dds::Participant p(Domain());
  dds::RpcOptions busy;
  busy.workers = 2;
  busy.max_queued = 0;  // every request answered "server busy" unread
  Replicas rs(p, busy, [](const auto& rq, auto& rp) { Answer(rq, rp, -1.0); });
  RemotePredictor r(p, {std::chrono::milliseconds(800), "", true, 0.5});
  WaitForBoth(r);
  for (int k = 0; k < 6; ++k) {
    gp::BatchPrediction out;
    const auto st = r.Predict(Inputs(), false, out);
    ASSERT_TRUE(st.ok) << "call " << k << ": " << st.error;
    EXPECT_EQ(out.mean(0, 0), 2.0);
  }
  EXPECT_EQ(rs.bad_calls.load(), 0) << "a busy server's handler never runs";
  EXPECT_GE(rs.bad.refused_busy(), 1u);
  EXPECT_EQ(rs.bad.refused_busy(), r.failovers());
}

TEST(RemotePredictorFailover, ARefusalIsNotRetriedAndAPinnedServerIsNotLeft) {
  dds::Participant p(Domain());
  Replicas rs(p, {}, [](const auto&, auto& rp) {
    rp.status = rockex_PREDICT_NON_FINITE_INPUT;
    dds::CopyString(rp.error, "inputs must be finite");
  });
  RemotePredictor pinned(p, {std::chrono::milliseconds(500), "bad", true, 0.5});
  ASSERT_TRUE(pinned.WaitForServer(10s));
  gp::BatchPrediction out;
  const auto st = pinned.Predict(Inputs(), false, out);
  EXPECT_FALSE(st.ok);
  EXPECT_NE(st.error.find("inputs must be finite"), std::string::npos) << st.error;
  EXPECT_EQ(pinned.failovers(), 0u);
  EXPECT_EQ(pinned.round_trips(), 1u);
  EXPECT_EQ(rs.good_calls.load(), 0);
}

TEST(RemotePredictorFailover, BadOptionsThrow) {
  dds::Participant p(Domain());
  EXPECT_THROW(RemotePredictor(p, {std::chrono::milliseconds(500), "", true, 0.0}), std::invalid_argument);
  EXPECT_THROW(RemotePredictor(p, {std::chrono::milliseconds(0), "", true, 0.5}), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::model_client
