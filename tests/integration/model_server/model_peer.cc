// rockex-model-peer: a model-server client process for integration tests.
//   predict --input X.csv --repeat R        R batches of all of X; prints one JSON line
//                                           {"ok":..,"identical":..,"mean":[..],"variance":[..],"model_version":..}
//   bad                                      malformed requests; prints {"case":..,"status":..,"error":..} lines
//   reload --path M.pb                       hot swap on the server; prints the reply
//   hammer --input X.csv --seconds S         calls continuously; prints "answered version V" when V first
//                                            answers, then {"calls":..,"failed":..,"versions":[..]}
#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <set>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "dds/rpc_client.h"
#include "dds/waitset.h"
#include "model_client/remote_predictor.h"
#include "rig/dataset.h"
#include "util/cli.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
using nlohmann::json;

json Flatten(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    for (Eigen::Index c = 0; c < m.cols(); ++c) v.push_back(m(r, c));
  }
  return v;
}

int Predict(const dds::Participant& p, const std::string& input, int repeat) {
  model_client::RemotePredictor rp(p, {std::chrono::milliseconds(5000), "", true});
  if (!rp.WaitForServer(20s)) return 1;
  const Eigen::MatrixXd x = rig::ReadInputs(input);
  gp::BatchPrediction first, out;
  bool identical = true;
  for (int i = 0; i < repeat; ++i) {
    const auto st = rp.Predict(x, false, i == 0 ? first : out);
    if (!st.ok) {
      std::cout << json{{"ok", false}, {"error", st.error}}.dump() << std::endl;
      return 1;
    }
    if (i > 0) identical = identical && out.mean == first.mean && out.variance == first.variance;
  }
  std::cout << json{{"ok", true},
                    {"identical", identical},
                    {"mean", Flatten(first.mean)},
                    {"variance", Flatten(first.variance)},
                    {"model_version", rp.last_model_version()},
                    {"server", rp.last_server()}}
                   .dump()
            << std::endl;
  return 0;
}

int Bad(const dds::Participant& p) {
  dds::RpcClient<rockex_PredictRequest, rockex_PredictReply> client(p, dds::kModelPartition);
  if (!client.WaitForServer(20s)) return 1;
  auto send = [&](const std::string& name, uint32_t n_points, std::vector<double> inputs) {
    dds::Owned<rockex_PredictRequest> rq;
    rq->n_points = n_points;
    dds::BorrowInto(rq->inputs, inputs);
    auto r = client.Call(*rq, 5s);
    rq->inputs = {};
    std::cout << json{{"case", name}, {"rpc", dds::ToString(r.status)},
                      {"status", r.reply->status}, {"error", std::string(r.reply->error)}}
                     .dump()
              << std::endl;
  };
  std::vector<double> good(8, 0.01);
  std::vector<double> nan = good;
  nan[3] = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> inf = good;
  inf[0] = std::numeric_limits<double>::infinity();
  send("nan", 1, nan);
  send("inf", 1, inf);
  send("wrong_size", 1, std::vector<double>(7, 0.0));
  send("zero_points", 0, {});
  send("too_many", 600, std::vector<double>(600 * 8, 0.01));
  send("good", 1, good);
  return 0;
}

int Reload(const dds::Participant& p, const std::string& path) {
  dds::RpcClient<rockex_ModelReloadRequest, rockex_ModelReloadReply> client(p, dds::kModelPartition);
  if (!client.WaitForServer(20s)) return 1;
  dds::Owned<rockex_ModelReloadRequest> rq;
  dds::CopyString(rq->model_path, path);
  auto r = client.Call(*rq, 30s);
  std::cout << json{{"rpc", dds::ToString(r.status)},
                    {"status", r.ok() || r.status == dds::RpcStatus::kServerError ? r.reply->status : -99},
                    {"version", r.ok() ? r.reply->model_version : 0},
                    {"error", r.error}}
                   .dump()
            << std::endl;
  return 0;
}

int Hammer(const dds::Participant& p, const std::string& input, double seconds) {
  model_client::RemotePredictor rp(p, {std::chrono::milliseconds(5000), "", true});
  if (!rp.WaitForServer(20s)) return 1;
  const Eigen::MatrixXd x = rig::ReadInputs(input);
  std::cout << "hammering" << std::endl;
  uint64_t calls = 0, failed = 0;
  std::set<uint32_t> versions;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  gp::BatchPrediction out;
  while (std::chrono::steady_clock::now() < end) {
    ++calls;
    if (!rp.Predict(x, false, out).ok) {
      ++failed;
    } else if (versions.insert(rp.last_model_version()).second) {
      // The test swaps models on these lines, not after a sleep.
      std::cout << "answered version " << rp.last_model_version() << std::endl;
    }
  }
  std::cout << json{{"calls", calls}, {"failed", failed}, {"versions", versions}}.dump() << std::endl;
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"model-server test client", "rockex-model-peer"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  std::string mode, input, path;
  int repeat = 1;
  double seconds = 3;
  app.add_option("mode", mode)->required();
  app.add_option("--input", input);
  app.add_option("--repeat", repeat);
  app.add_option("--path", path);
  app.add_option("--seconds", seconds);
  if (auto code = util::Parse(app, argc, argv)) return *code;
  try {
    dds::Participant p(common.domain, common.dds_config);
    if (mode == "predict") return Predict(p, input, repeat);
    if (mode == "bad") return Bad(p);
    if (mode == "reload") return Reload(p, path);
    if (mode == "hammer") return Hammer(p, input, seconds);
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rockex-model-peer: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
