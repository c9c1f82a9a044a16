// rockex-model_server: serves batched GP predictions of the rock-motion
// model to any number of rigs over DDS (partition "model"), publishes
// ModelStatus, and hot-swaps the model on request or SIGHUP.
#include <unistd.h>

#include <atomic>
#include <algorithm>
#include <chrono>
#include <thread>
#include <iostream>

#include <spdlog/spdlog.h>

#include "dds/endpoint.h"
#include "dds/error.h"
#include "dds/rpc_server.h"
#include "dds/waitset.h"
#include "model_server/predict_dds.h"
#include "model_server/predict_service.h"
#include "util/cli.h"
#include "util/logging.h"
#include "util/ready.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;

int64_t WallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::string DefaultServerId() {
  char host[64] = {};
  gethostname(host, sizeof host - 1);
  return std::string(host) + "-" + std::to_string(getpid());
}

int Run(const util::CommonOptions& common, const std::string& model_path, std::string server_id,
        const model_server::PredictLimits& limits, double status_period_s, const std::string& dispatch,
        unsigned workers) {
  model_server::ModelHolder holder;
  model_server::ServedModel served;
  try {
    served = holder.Load(model_path);
  } catch (const std::exception& e) {
    spdlog::error("cannot load model: {}", e.what());
    return 1;
  }
  spdlog::info("model {} loaded from {}: {}, N={}, M={} (server {})", served.model->file_hash, model_path,
               gp::ModelKindName(served.model->model->kind()), served.model->model->training_size(),
               served.model->model->inducing_size(), server_id);

  dds::Participant p(common.domain, common.dds_config);
  dds::RpcOptions opts;
  opts.dispatch = dispatch == "thread" ? dds::RpcOptions::Dispatch::kThread : dds::RpcOptions::Dispatch::kListener;
  opts.workers = workers;
  std::atomic<uint64_t> served_requests{0}, refused{0};
  dds::RpcServer<rockex_PredictRequest, rockex_PredictReply> predict(
      p, dds::kModelPartition, server_id,
      [&](const rockex_PredictRequest& rq, rockex_PredictReply& rp) {
        model_server::ToDds(model_server::HandlePredict(holder, limits, model_server::QueryOf(rq)), rp);
        ++served_requests;
        if (rp.status != rockex_RPC_OK) {
          // One line per refusal is fine: a refusal means a client bug.
          ++refused;
          spdlog::warn("refused request {} from client {:016x}: {}", rq.seq, rq.client_id, rp.error);
        }
      },
      opts);

  std::atomic<bool> status_dirty{true};
  auto reload = [&](const std::string& path) -> std::pair<bool, std::string> {
    const std::string use = path.empty() ? holder.Current().path : path;
    try {
      auto s = holder.Load(use);
      spdlog::info("hot swap: model {} version {} from {} ({}, N={}, M={})", s.model->file_hash, s.version, use,
                   gp::ModelKindName(s.model->model->kind()), s.model->model->training_size(),
                   s.model->model->inducing_size());
      status_dirty = true;
      return {true, ""};
    } catch (const std::exception& e) {
      spdlog::error("hot swap from {} failed, keeping version {}: {}", use, holder.Current().version, e.what());
      return {false, e.what()};
    }
  };
  dds::RpcServer<rockex_ModelReloadRequest, rockex_ModelReloadReply> reloader(
      p, dds::kModelPartition, server_id,
      [&](const rockex_ModelReloadRequest& rq, rockex_ModelReloadReply& rp) {
        auto [ok, why] = reload(rq.model_path);
        const auto s = holder.Current();
        rp.status = ok ? rockex_RPC_OK : rockex_MODEL_RELOAD_FAILED;
        dds::CopyString(rp.error, why);
        dds::CopyString(rp.model_id, s.model->file_hash);
        rp.model_version = s.version;
        rp.training_size = static_cast<uint32_t>(s.model->model->training_size());
      },
      // Loading takes a while: not on the receive thread.
      dds::RpcOptions{256, std::chrono::milliseconds(2000), dds::RpcOptions::Dispatch::kThread});
  dds::Shutdown::OnHangup([&] { reload(""); });

  dds::Writer<rockex_ModelStatus> status(p, dds::kModelPartition, dds::profile::Status(1));
  auto publish_status = [&](bool ready, double load_rps) {
    dds::Owned<rockex_ModelStatus> s;
    const auto cur = holder.Current();
    dds::CopyString(s->server_id, server_id);
    s->stamp_ns = WallNs();
    s->ready = ready;
    dds::CopyString(s->model_id, cur.model->file_hash);
    s->model_version = cur.version;
    s->training_size = static_cast<uint32_t>(cur.model->model->training_size());
    s->model_kind = cur.model->model->kind() == gp::ModelKind::kSparseVariational ? rockex_MODEL_SPARSE_VARIATIONAL
                                                                                   : rockex_MODEL_EXACT;
    s->inducing_size = static_cast<uint32_t>(cur.model->model->inducing_size());
    s->max_batch = limits.max_batch;
    s->requests_served = served_requests.load();
    s->load_rps = load_rps;
    for (int d = 0; d < 8; ++d) {
      s->input_min[d] = cur.model->input_min[d];
      s->input_max[d] = cur.model->input_max[d];
    }
    status.Write(*s);
  };

  predict.Start();
  reloader.Start();
  publish_status(true, 0);
  spdlog::info("serving Predict as '{}' (max batch {}, dispatch {}, {} worker(s))", server_id, limits.max_batch,
               dispatch, workers);
  util::AnnounceReady(server_id);

  dds::ShutdownGuard guard(p);
  dds::WaitSet ws(p);
  ws.Attach(guard.get(), 1);
  uint64_t last_count = 0;
  auto last_t = std::chrono::steady_clock::now();
  const auto period = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(status_period_s));
  while (!dds::Shutdown::Requested()) {
    ws.Wait(period);
    const auto now = std::chrono::steady_clock::now();
    const double dt = std::chrono::duration<double>(now - last_t).count();
    const uint64_t count = served_requests.load();
    publish_status(true, dt > 0 ? static_cast<double>(count - last_count) / dt : 0.0);
    last_count = count;
    last_t = now;
  }
  publish_status(false, 0);
  predict.Stop();
  reloader.Stop();
  spdlog::info("stopped after {} requests ({} refused, {} answered busy)", served_requests.load(), refused.load(),
               predict.refused_busy());
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex model server: batched GP predictions for many rigs over DDS", "rockex-model_server"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  std::string model_path, server_id = DefaultServerId(), dispatch = "listener";
  model_server::PredictLimits limits;
  double status_period_s = 1.0;
  // One prediction per core at once: a compute node serving many rigs uses
  // all of its cores (predictions are read-only on the shared model).
  unsigned workers = std::max(1u, std::thread::hardware_concurrency());
  app.add_option("--model", model_path, "trained model file (rockex train)")->required()->check(CLI::ExistingFile);
  app.add_option("--server-id", server_id, "this replica's id (default <host>-<pid>)")->capture_default_str();
  app.add_option("--max-batch", limits.max_batch, "points per request")->capture_default_str()->check(CLI::Range(1u, 1u << 20));
  app.add_option("--status-period", status_period_s, "seconds between ModelStatus samples")
      ->capture_default_str()
      ->check(CLI::Range(0.05, 60.0));
  app.add_option("--dispatch", dispatch, "where predictions run: listener (lowest latency) or thread")
      ->check(CLI::IsMember({"listener", "thread"}))
      ->capture_default_str();
  app.add_option("--workers", workers,
                 "predictions run at once (default: one per core; 1 serves on the dispatch thread itself)")
      ->capture_default_str()
      ->check(CLI::Range(1u, 256u));
  if (auto code = util::Parse(app, argc, argv)) return *code;
  util::SetupLogging("model_server", "-", common.log_level);
  try {
    return Run(common, model_path, server_id, limits, status_period_s, dispatch, workers);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return util::ExitCodeFor(e);
  }
}
