// rockex-cli-requires: rockex_dds rockex_dds_echo
// `rockex bench rpc`: round-trip latency (p50/p99) and calls/s of a small
// request/reply between two processes, next to `ddsperf ping/pong` measured
// in the same run on the same machine, as a ratio. With `--security DIR`
// the same calls run twice, plain and then with DDS Security (both sides
// the PKI's "bench" identity), and the secure/plain ratios are printed.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <deque>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <numeric>
#include <optional>
#include <regex>
#include <thread>

#include <nlohmann/json.hpp>

#include "util/percentile.h"
#include "cli/command.h"
#include "cli/self_path.h"
#include "dds/echo_types.h"
#include "dds/rpc_client.h"
#include "dds/rpc_server.h"
#include "dds/waitset.h"
#include "util/process.h"

namespace {
using namespace rockex;
using namespace std::chrono_literals;
using EchoClient = dds::RpcClient<rockex_EchoRequest, rockex_EchoReply>;
using EchoServer = dds::RpcServer<rockex_EchoRequest, rockex_EchoReply>;

struct BenchOptions {
  std::string what;
  bool serve = false;
  int calls = 20000;
  int window = 32;
  int payload_bytes = 12;
  double ddsperf_s = 6;
  bool json = false;
};

using util::Percentile;

int Serve(const util::CommonOptions& common) {
  dds::Shutdown::Install();
  dds::Participant p(common.domain, common.dds_config);
  dds::ShutdownGuard guard(p);
  EchoServer server(
      p, "bench", "bench-server",
      [](const rockex_EchoRequest& rq, rockex_EchoReply& rp) {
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
  std::cout << "serving" << std::endl;
  dds::WaitSet ws(p);
  ws.Attach(guard.get(), 1);
  while (!dds::Shutdown::Requested()) ws.Wait(1s);
  return 0;
}

// Median over ddsperf's per-second reports of its 50% and 99% round trip (us).
std::pair<double, double> DdsPerf(int domain, double seconds) {
  const std::string d = std::to_string(domain);
  const std::string dur = std::to_string(static_cast<int>(seconds) + 1);
  util::Process pong({"/usr/bin/ddsperf", "-i", d, "-D", std::to_string(static_cast<int>(seconds) + 3), "pong"});
  std::this_thread::sleep_for(300ms);
  util::Process ping({"/usr/bin/ddsperf", "-i", d, "-D", dur, "ping"});
  std::vector<double> p50, p99;
  const std::regex re(R"(size \d+ mean [0-9.]+us min [0-9.]+us 50% ([0-9.]+)us 90% [0-9.]+us 99% ([0-9.]+)us)");
  for (const auto& line : ping.ReadAll(std::chrono::seconds(static_cast<int>(seconds) + 10))) {
    std::smatch m;
    if (std::regex_search(line, m, re)) {
      p50.push_back(std::stod(m[1]));
      p99.push_back(std::stod(m[2]));
    }
  }
  ping.Wait(5s);
  pong.Signal(SIGTERM);
  pong.Wait(5s);
  if (p50.size() > 1) {  // the first report includes discovery
    p50.erase(p50.begin());
    p99.erase(p99.begin());
  }
  return {Percentile(p50, 0.5), Percentile(p99, 0.5)};
}

struct Phase {
  std::vector<double> rtt_us;
  int failures = 0;
  double serial_s = 0, pipelined_s = 0;
};

// One server process and one client participant, plain or secure.
std::optional<Phase> Measure(const BenchOptions& o, const util::CommonOptions& common, bool secure) {
  const std::string self = cli::SelfPath().string();
  const int domain = common.domain;
  // The server of the plain phase is plain whatever ROCKEX_SECURITY says.
  util::Process server({self, "--log-level", common.log_level, "bench", "rpc", "--serve", "--domain",
                        std::to_string(domain), "--security", secure ? common.security : std::string()});
  if (!server.WaitFor("serving", 20s)) {
    std::cerr << "rockex bench rpc: error: server did not start\n";
    return std::nullopt;
  }
  std::optional<dds::SecurityIdentity> identity;
  if (secure) identity = dds::ProcessSecurity();
  dds::Participant p(domain, common.dds_config, identity);
  EchoClient client(p, "bench");
  if (!client.WaitForServer(20s)) {
    std::cerr << "rockex bench rpc: error: server not matched\n";
    return std::nullopt;
  }
  std::vector<uint8_t> payload(static_cast<std::size_t>(o.payload_bytes), 0x5a);
  dds::Owned<rockex_EchoRequest> rq;
  dds::BorrowInto(rq->payload, payload);
  auto one = [&](int64_t v) {
    rq->value = v;
    return client.Call(*rq, 2s);
  };
  for (int i = 0; i < 2000; ++i) one(i);  // warm up
  Phase ph;
  std::vector<double>& rtt_us = ph.rtt_us;
  rtt_us.reserve(static_cast<std::size_t>(o.calls));
  int& failures = ph.failures;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.calls; ++i) {
    const auto a = std::chrono::steady_clock::now();
    auto r = one(i);
    const auto b = std::chrono::steady_clock::now();
    if (!r.ok() || r.reply->value != i) {
      ++failures;
      continue;
    }
    rtt_us.push_back(std::chrono::duration<double, std::micro>(b - a).count());
  }
  ph.serial_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // Pipelined: `window` calls in flight.
  std::deque<uint64_t> inflight;
  const auto t1 = std::chrono::steady_clock::now();
  for (int i = 0; i < o.calls; ++i) {
    if (static_cast<int>(inflight.size()) >= o.window) {
      if (!client.Wait(inflight.front(), 2s).ok()) ++failures;
      inflight.pop_front();
    }
    rq->value = i;
    inflight.push_back(client.Send(*rq));
  }
  for (auto s : inflight) {
    if (!client.Wait(s, 2s).ok()) ++failures;
  }
  ph.pipelined_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
  server.Signal(SIGTERM);
  server.Wait(5s);
  rq->payload = {};  // borrowed
  return ph;
}

int BenchRpc(const BenchOptions& o, const util::CommonOptions& common) {
  if (o.serve) return Serve(common);
  const int domain = common.domain;
  // ddsperf before and after our run, so a change in machine load between the
  // two measurements shows up in both (these machines are noisy).
  const auto before = DdsPerf(domain + 1, o.ddsperf_s / 2);
  const auto plain = Measure(o, common, false);
  if (!plain) return 1;
  std::optional<Phase> secure;
  if (!common.security.empty()) {
    secure = Measure(o, common, true);
    if (!secure) return 1;
  }
  const std::vector<double>& rtt_us = plain->rtt_us;
  const int failures = plain->failures + (secure ? secure->failures : 0);
  const double serial_s = plain->serial_s, pipelined_s = plain->pipelined_s;

  const auto after = DdsPerf(domain + 1, o.ddsperf_s / 2);
  const double ddsperf_p50 = (before.first + after.first) / 2, ddsperf_p99 = (before.second + after.second) / 2;
  const double p50 = Percentile(rtt_us, 0.5), p99 = Percentile(rtt_us, 0.99);
  nlohmann::json j{{"calls", o.calls},
                   {"payload_bytes", o.payload_bytes},
                   {"failures", failures},
                   {"rpc_p50_us", p50},
                   {"rpc_p99_us", p99},
                   {"rpc_serial_calls_per_s", o.calls / serial_s},
                   {"rpc_pipelined_calls_per_s", o.calls / pipelined_s},
                   {"pipeline_window", o.window},
                   {"ddsperf_p50_us", ddsperf_p50},
                   {"ddsperf_p99_us", ddsperf_p99},
                   {"p50_ratio_vs_ddsperf", ddsperf_p50 > 0 ? p50 / ddsperf_p50 : 0.0}};
  double sp50 = 0, sp99 = 0;
  if (secure) {
    sp50 = Percentile(secure->rtt_us, 0.5);
    sp99 = Percentile(secure->rtt_us, 0.99);
    j["secure_rpc_p50_us"] = sp50;
    j["secure_rpc_p99_us"] = sp99;
    j["secure_rpc_serial_calls_per_s"] = o.calls / secure->serial_s;
    j["secure_rpc_pipelined_calls_per_s"] = o.calls / secure->pipelined_s;
    j["secure_over_plain_p50"] = sp50 / p50;
    j["secure_over_plain_p99"] = sp99 / p99;
  }
  if (o.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("rpc round trip (%d calls, %d-byte payload, 2 processes, loopback)\n", o.calls, o.payload_bytes);
    std::printf("  rockex rpc   p50 %8.1f us   p99 %8.1f us   serial %8.0f calls/s   pipelined(%d) %8.0f calls/s\n", p50,
                p99, o.calls / serial_s, o.window, o.calls / pipelined_s);
    if (secure) {
      std::printf("  secure rpc   p50 %8.1f us   p99 %8.1f us   serial %8.0f calls/s   pipelined(%d) %8.0f calls/s\n",
                  sp50, sp99, o.calls / secure->serial_s, o.window, o.calls / secure->pipelined_s);
      std::printf("  secure / plain: p50 %.2fx  p99 %.2fx\n", sp50 / p50, sp99 / p99);
    }
    std::printf("  ddsperf ping p50 %8.1f us   p99 %8.1f us   (same run)\n", ddsperf_p50, ddsperf_p99);
    std::printf("  ratio p50 rockex/ddsperf: %.2f   failures: %d\n", ddsperf_p50 > 0 ? p50 / ddsperf_p50 : 0.0,
                failures);
  }
  return failures == 0 ? 0 : 1;
}

const cli::Registrar kBench{
    "bench", "benchmarks that need real processes: `rockex bench rpc`",
    [](CLI::App& app, const util::CommonOptions& common) {
      auto o = std::make_shared<BenchOptions>();
      app.add_option("what", o->what, "what to benchmark")->required()->check(CLI::IsMember({"rpc"}));
      app.add_flag("--serve", o->serve, "(internal) run the server side");
      app.add_option("--calls", o->calls, "calls per phase")->capture_default_str();
      app.add_option("--window", o->window, "calls in flight in the pipelined phase")->capture_default_str();
      app.add_option("--payload", o->payload_bytes, "request payload bytes")->capture_default_str();
      app.add_option("--ddsperf-seconds", o->ddsperf_s, "ddsperf ping duration")->capture_default_str();
      app.add_flag("--json", o->json, "print JSON");
      return [o, &common] { return BenchRpc(*o, common); };
    }};
}  // namespace
