// The simulated rig as processes, and the test's DDS side of it.
#include "rig_harness.h"

#include <signal.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rockex::test {
namespace {
using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

void Append(std::vector<std::string>& to, const std::vector<std::string>& more) {
  to.insert(to.end(), more.begin(), more.end());
}

}  // namespace

RigProcesses::RigProcesses(const RigProcessOptions& o) {
  std::filesystem::create_directories(o.work_dir);
  const std::string calibration = o.work_dir + "/calibration.txt";
  std::ofstream(calibration) << "# Motive Y-up, as streamed by default\npreset = motive_y_up\n";
  const std::string domain = std::to_string(TestDomain());
  std::string dest = "127.0.0.1:9";  // discard port when there is no bridge
  if (o.with_bridge) {
    std::vector<std::string> argv{BinPath("rockex-mocap_bridge"), "--domain", domain, "--rig", o.rig, "--port", "0",
                                  "--calibration", calibration};
    Append(argv, o.bridge_args);
    bridge_ = std::make_unique<Process>(argv, std::vector<std::string>{}, o.work_dir + "/mocap_bridge.log");
    const auto line = bridge_->WaitFor("listening", 20s);
    if (!line) throw std::runtime_error("mocap_bridge did not start (see " + o.work_dir + "/mocap_bridge.log)");
    dest = "127.0.0.1:" + line->substr(line->find(' ') + 1);
  }
  rig_sim_log_ = o.work_dir + "/rig_sim.log";
  std::vector<std::string> argv{BinPath("rockex-rig_sim"), "--domain", domain, "--rig", o.rig, "--natnet-dest", dest,
                                "--calibration", calibration, "--cache-dir", o.cache_dir.empty() ? o.work_dir + "/soil-cache" : o.cache_dir};
  Append(argv, o.rig_sim_args);
  rig_sim_ = std::make_unique<Process>(argv, std::vector<std::string>{}, rig_sim_log_);
  if (!rig_sim_->WaitFor("ready", 120s)) throw std::runtime_error("rig_sim did not start (see " + rig_sim_log_ + ")");
  arm_driver_ = std::make_unique<Process>(
      std::vector<std::string>{BinPath("rockex-arm_driver"), "--backend", "sim", "--domain", domain, "--rig", o.rig,
                               "--idle-state-period-s", "0.2"},
      std::vector<std::string>{}, o.work_dir + "/arm_driver.log");
}

RigProcesses::~RigProcesses() { Stop(); }

int RigProcesses::Stop() {
  int code = -1;
  for (Process* p : {arm_driver_.get(), rig_sim_.get(), bridge_.get()}) {
    if (p == nullptr || !p->Running()) continue;
    p->Signal(SIGINT);
  }
  for (Process* p : {arm_driver_.get(), rig_sim_.get(), bridge_.get()}) {
    if (p == nullptr) continue;
    const auto c = p->Wait(10s);
    if (!c) p->Signal(SIGKILL), p->Wait(5s);
    if (p == rig_sim_.get() && c) code = *c;
  }
  return code;
}

double ProcessCpuSeconds(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');
  if (close == std::string::npos) return -1.0;
  std::istringstream fields(text.substr(close + 2));
  std::string f;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {  // field 3 is the state
    if (i == 14) utime = std::stod(f);
    if (i == 15) stime = std::stod(f);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

RigClient::RigClient(const std::string& rig)
    : p_(TestDomain()),
      reset_(p_, dds::RigPartition(rig)),
      commands_(p_, dds::RigPartition(rig), dds::profile::Command()),
      states_(p_, dds::RigPartition(rig), dds::profile::Sensor(4096)),
      truth_(p_, dds::RigPartition(rig), dds::profile::Recorder(65536)),
      poses_(p_, dds::RigPartition(rig), dds::profile::Recorder(65536)),
      events_(p_, dds::RigPartition(rig), dds::profile::Status(8)) {}

bool RigClient::Connect(std::chrono::milliseconds timeout) {
  const auto deadline = Clock::now() + timeout;
  if (!reset_.WaitForServer(timeout)) return false;
  if (!commands_.WaitForReaders(1, deadline - Clock::now())) return false;
  return DrainUntil([&] { return last_state.has_value(); }, std::chrono::duration_cast<std::chrono::milliseconds>(
                                                                 deadline - Clock::now()));
}

void RigClient::Drain() {
  for (auto& s : states_.TakeValid(4096)) {
    states.push_back(*s);
    last_state = *s;
  }
  for (auto& s : truth_.TakeValid(4096)) truth.push_back(*s);
  for (auto& s : poses_.TakeValid(4096)) poses.push_back(*s);
  for (auto& s : events_.TakeValid(64)) events.push_back(*s);
}

RigClient::ResetResult RigClient::Reset(uint32_t episode, const std::string& rock_id, uint64_t seed,
                                        std::chrono::milliseconds timeout) {
  ResetResult out;
  dds::Owned<rockex_SimResetRequest> req;
  req->episode = episode;
  req->soil = rockex_SOIL_FLAT;
  dds::CopyString(req->rock_id, rock_id);
  req->seed = seed;
  req->rock_x_m = req->bucket_x_m = req->bucket_z_m = req->bucket_theta_rad = std::nan("");
  const std::size_t truth_before = truth.size();
  auto r = reset_.Call(*req, timeout);
  if (!r.ok()) {
    out.error = std::string(dds::ToString(r.status)) + ": " + r.error;
    return out;
  }
  out.reply = *r.reply;
  std::optional<rockex_GroundTruth> gt;
  const bool got_truth = DrainUntil(
      [&] {
        for (std::size_t i = truth_before; i < truth.size(); ++i) {
          if (truth[i].episode == episode) {
            gt = truth[i];
            return true;
          }
        }
        return false;
      },
      timeout);
  if (!got_truth) {
    out.error = "no GroundTruth after the reset";
    return out;
  }
  out.truth = *gt;
  const bool idle = DrainUntil(
      [&] {
        return last_state && last_state->mode == rockex_BUCKET_IDLE && last_state->x_m == gt->bucket_x_m &&
               last_state->z_m == gt->bucket_z_m && last_state->theta_rad == gt->bucket_theta_rad;
      },
      timeout);
  if (!idle) {
    out.error = "the arm driver did not report itself idle at the new bucket pose";
    return out;
  }
  out.idle = *last_state;
  out.ok = true;
  return out;
}

std::optional<rockex_BucketState> RigClient::Relative(double dx_m, double dz_m, double dtheta_rad, double duration_s,
                                                      std::chrono::milliseconds timeout) {
  Drain();
  rockex_BucketCommand c{};
  const uint64_t id = next_command_id_++;
  c.command_id = id;
  c.kind = rockex_COMMAND_RELATIVE;
  c.dx_m = dx_m;
  c.dz_m = dz_m;
  c.dtheta_rad = dtheta_rad;
  c.duration_s = duration_s;
  c.issued_ns = last_state ? last_state->stamp_ns : 0;
  dds::CopyString(c.source, "systest");
  commands_.Write(c);
  std::optional<rockex_BucketState> done;
  DrainUntil(
      [&] {
        if (last_state && (last_state->last_completed_command_id == id || last_state->last_rejected_command_id == id ||
                           last_state->mode == rockex_BUCKET_HOLDING)) {
          if (last_state->last_completed_command_id == id && last_state->mode == rockex_BUCKET_IDLE) done = last_state;
          return true;
        }
        return false;
      },
      timeout);
  return done;
}

}  // namespace rockex::test
