// rockex-dds-peer: the other process in DDS integration tests and the rpc
// benchmark. Modes:
//   publish     --partition P --k K --readers N     one pattern sample of every type
//   subscribe   --partition P --expect N --timeout-ms T   prints {"topic":..,"sample":..} lines
//   echo-server --partition P --id S                serve rq/Echo until SIGTERM
//   rpc-client  --partition P --calls N --window W --targets a,b --timeout-ms T
//   call-after  --partition P --go-file F --timeout-ms T   print "waiting for a server", match, print
//                                                          "matched", wait for F, call once
#include <chrono>
#include <deque>
#include <fstream>
#include <filesystem>
#include <iostream>
#include <map>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "dds/endpoint.h"
#include "dds/json.h"
#include "dds/echo_types.h"
#include "dds/rpc_client.h"
#include "dds/rpc_server.h"
#include "dds/waitset.h"
#include "patterns.h"
#include "util/cli.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
using EchoClient = dds::RpcClient<rockex_EchoRequest, rockex_EchoReply>;
using EchoServer = dds::RpcServer<rockex_EchoRequest, rockex_EchoReply>;

int Publish(const dds::Participant& p, const std::string& partition, int k, uint32_t readers) {
  std::vector<std::thread> threads;
  for (const auto& c : test::AllTypes()) {
    threads.emplace_back([&, c] { c.publish(p, partition, k, readers); });
  }
  for (auto& t : threads) t.join();
  std::cout << "published" << std::endl;
  return 0;
}

int Subscribe(const dds::Participant& p, const std::string& partition, int expect, int timeout_ms) {
  std::vector<std::pair<std::string, std::function<void(std::vector<nlohmann::json>&)>>> polls;
  for (const auto& c : test::AllTypes()) polls.emplace_back(c.topic, c.subscribe(p, partition));
  std::cout << "subscribed" << std::endl;
  int got = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < deadline && (expect < 0 || got < expect)) {
    for (auto& [topic, poll] : polls) {
      std::vector<nlohmann::json> out;
      poll(out);
      for (auto& j : out) {
        std::cout << nlohmann::json{{"topic", topic}, {"sample", j}}.dump() << std::endl;
        ++got;
      }
    }
    std::this_thread::sleep_for(2ms);
  }
  std::cout << "done " << got << std::endl;
  return 0;
}

int ServeEcho(const dds::Participant& p, const std::string& partition, const std::string& id) {
  dds::ShutdownGuard guard(p);
  EchoServer server(p, partition, id, [](const rockex_EchoRequest& rq, rockex_EchoReply& rp) {
    rp.value = rq.value;
    const uint32_t n = rq.payload._length;
    if (n > 0) {
      rp.payload._buffer = static_cast<uint8_t*>(dds_alloc(n));
      std::memcpy(rp.payload._buffer, rq.payload._buffer, n);
      rp.payload._length = rp.payload._maximum = n;
      rp.payload._release = true;
    }
  });
  server.Start();
  std::cout << "serving " << id << std::endl;
  dds::WaitSet ws(p);
  ws.Attach(guard.get(), 1);
  while (!dds::Shutdown::Requested()) ws.Wait(1s);
  server.Stop();
  std::cerr << "served " << server.served() << std::endl;
  return 0;
}

std::vector<std::string> Split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

int RpcClientRun(const dds::Participant& p, const std::string& partition, int calls, int window,
                 const std::string& targets_csv, int timeout_ms) {
  EchoClient client(p, partition);
  const auto targets = Split(targets_csv);
  for (const auto& t : targets) {
    if (!client.WaitForServer(20s, t)) {
      std::cout << nlohmann::json{{"error", "server " + t + " not matched"}}.dump() << std::endl;
      return 1;
    }
  }
  if (targets.empty() && !client.WaitForServer(20s)) return 1;
  struct Sent {
    uint64_t seq;
    int64_t value;
    std::string target;
  };
  std::deque<Sent> inflight;
  uint64_t ok = 0, misrouted = 0, lost = 0, server_errors = 0;
  std::map<std::string, uint64_t> per_server;
  const int64_t base = static_cast<int64_t>(client.client_id() & 0xffffff) << 20;
  auto collect = [&](const Sent& s) {
    auto r = client.Wait(s.seq, std::chrono::milliseconds(timeout_ms));
    if (r.status == dds::RpcStatus::kTimeout || r.status == dds::RpcStatus::kNoServer) {
      ++lost;
      return;
    }
    if (r.status == dds::RpcStatus::kServerError) ++server_errors;
    const bool right = r.reply->client_id == client.client_id() && r.reply->seq == s.seq &&
                       r.reply->value == s.value && (s.target.empty() || s.target == r.server_id);
    if (right) {
      ++ok;
      ++per_server[r.server_id];
    } else {
      ++misrouted;
    }
  };
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < calls; ++i) {
    if (static_cast<int>(inflight.size()) >= window) {
      collect(inflight.front());
      inflight.pop_front();
    }
    dds::Owned<rockex_EchoRequest> rq;
    rq->value = base + i;
    const std::string target = targets.empty() ? "" : targets[static_cast<std::size_t>(i) % targets.size()];
    const uint64_t seq = client.Send(*rq, target);
    inflight.push_back({seq, rq->value, target});
  }
  while (!inflight.empty()) {
    collect(inflight.front());
    inflight.pop_front();
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // Not synchronisation: a window in which a duplicate reply, if the
  // server sent one, would show up (its absence cannot be waited for).
  std::this_thread::sleep_for(200ms);
  nlohmann::json j{{"calls", calls},           {"ok", ok},
                   {"misrouted", misrouted},   {"lost", lost},
                   {"server_errors", server_errors},
                   {"duplicates", client.late_replies()},
                   {"foreign", client.foreign_replies()},
                   {"per_server", per_server}, {"calls_per_s", calls / secs}};
  std::cout << j.dump() << std::endl;
  return 0;
}

int CallAfter(const dds::Participant& p, const std::string& partition, const std::string& go_file, int timeout_ms,
              int wait_server_ms) {
  EchoClient client(p, partition);
  const auto t0 = std::chrono::steady_clock::now();
  std::cout << "waiting for a server" << std::endl;  // the client's endpoints exist
  if (!client.WaitForServer(std::chrono::milliseconds(wait_server_ms))) {
    std::cout << nlohmann::json{{"matched", false}}.dump() << std::endl;
    return 1;
  }
  const double match_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "matched " << client.PreferredServer() << std::endl;
  if (!go_file.empty()) {
    while (!std::filesystem::exists(go_file)) std::this_thread::sleep_for(5ms);
  }
  dds::Owned<rockex_EchoRequest> rq;
  rq->value = 4242;
  const auto t1 = std::chrono::steady_clock::now();
  auto r = client.Call(*rq, std::chrono::milliseconds(timeout_ms));
  const double call_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
  std::cout << nlohmann::json{{"matched", true},
                              {"match_ms", match_ms},
                              {"status", dds::ToString(r.status)},
                              {"value", r.ok() ? r.reply->value : -1},
                              {"call_ms", call_ms}}
                   .dump()
            << std::endl;
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  dds::Shutdown::Install();
  CLI::App app{"rockex DDS test peer", "rockex-dds-peer"};
  util::CommonOptions common;
  util::AddCommonOptions(app, common);
  std::string mode, partition = "rig/test", targets, go_file, id = "echo";
  int k = 0, expect = -1, timeout_ms = 5000, calls = 100, window = 16, wait_server_ms = 20000;
  uint32_t readers = 1;
  app.add_option("mode", mode)->required();
  app.add_option("--partition", partition);
  app.add_option("--k", k);
  app.add_option("--readers", readers);
  app.add_option("--expect", expect);
  app.add_option("--timeout-ms", timeout_ms);
  app.add_option("--calls", calls);
  app.add_option("--window", window);
  app.add_option("--targets", targets);
  app.add_option("--id", id);
  app.add_option("--go-file", go_file);
  app.add_option("--wait-server-ms", wait_server_ms);
  if (auto code = util::Parse(app, argc, argv)) return *code;
  try {
    dds::Participant p(common.domain, common.dds_config);
    if (mode == "publish") return Publish(p, partition, k, readers);
    if (mode == "subscribe") return Subscribe(p, partition, expect, timeout_ms);
    if (mode == "echo-server") return ServeEcho(p, partition, id);
    if (mode == "rpc-client") return RpcClientRun(p, partition, calls, window, targets, timeout_ms);
    if (mode == "call-after") return CallAfter(p, partition, go_file, timeout_ms, wait_server_ms);
    std::cerr << "unknown mode " << mode << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "rockex-dds-peer: error: " << e.what() << "\n";
    return util::ExitCodeFor(e);
  }
}
