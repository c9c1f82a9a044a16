// rockex-cli-requires: rockex_estimator_offline rockex_estimator_options rockex_gp
// `rockex estimate`: runs the estimator service's core offline over an MCAP
// recording (RockPose, BucketState, BucketCommand, EpisodeEvent as CDR) and
// writes one CSV row per estimate. The recording's log time stands in for
// the service's monotonic clock (it bounds the step-end pose wait).
// Built into `rockex` by services/estimator/CMakeLists.txt (the requires line
// keeps the CLI's own glob from adding it before the estimator exists).
#include <cstdio>
#include <fstream>
#include <memory>

#include "cli/command.h"
#include "estimator/estimator_core.h"
#include "estimator/filter_options.h"
#include "estimator/offline.h"
#include "gp/model_file.h"

namespace {
using namespace rockex;

struct EstimateArgs {
  std::string model, recording, out;
  estimator::EstimatorConfig config;
};

std::string CsvQuote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

int RunEstimate(const EstimateArgs& a) {
  const gp::LoadedModel loaded = gp::LoadModelFile(a.model);
  const std::string model_id = "local:" + loaded.file_hash;
  estimator::EstimatorConfig config = a.config;
  estimator::SetModelFileDomain(config, loaded);  // the model file's domain, narrowed by explicit flags
  estimator::EstimatorCore core(*loaded.model, config, [&] { return estimator::ModelIdentity{model_id, 0}; });
  std::ofstream f(a.out, std::ios::binary | std::ios::trunc);
  if (!f) throw std::runtime_error("cannot write " + a.out);
  f << "episode,step,command_id,stamp_ns,x_rb,z_rb,theta_r,theta_b,lambda_r,var_x_rb,var_z_rb,var_theta_r,"
       "var_theta_b,var_lambda_r,innovation_x,innovation_z,innovation_theta,nis,updated,stale,reason\n";
  const estimator::OfflineStats stats = estimator::EstimateRecording(a.recording, core, [&](const rig::RockEstimate& e) {
    char buf[640];
    std::snprintf(buf, sizeof buf,
                  "%u,%llu,%llu,%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,%.6g,%.6g,%.9g,%.9g,%.9g,%.6g,%d,%d,",
                  e.episode, static_cast<unsigned long long>(e.step), static_cast<unsigned long long>(e.command_id),
                  static_cast<long long>(e.stamp_ns), e.mean(0), e.mean(1), e.mean(2), e.mean(3), e.mean(4),
                  e.covariance(0, 0), e.covariance(1, 1), e.covariance(2, 2), e.covariance(3, 3), e.covariance(4, 4),
                  e.innovation(0), e.innovation(1), e.innovation(2), e.nis, e.updated ? 1 : 0, e.stale ? 1 : 0);
    f << buf << CsvQuote(e.reason) << '\n';
  });
  f.close();
  if (!f) throw std::runtime_error("cannot write " + a.out);
  std::fprintf(stderr, "estimate: %llu messages -> %llu estimates (%llu stale, %llu undecodable samples) in %s\n",
               static_cast<unsigned long long>(stats.messages), static_cast<unsigned long long>(stats.estimates),
               static_cast<unsigned long long>(stats.stale), static_cast<unsigned long long>(stats.undecodable),
               a.out.c_str());
  return 0;
}

const rockex::cli::Registrar kEstimate{
    "estimate", "run the GP-UKF estimator offline over an MCAP recording",
    [](CLI::App& sub, const rockex::util::CommonOptions&) {
      auto args = std::make_shared<EstimateArgs>();
      auto& c = args->config;
      sub.add_option("--model", args->model, "model file")->required()->check(CLI::ExistingFile);
      sub.add_option("--recording", args->recording, "MCAP recording of one rig")->required()->check(CLI::ExistingFile);
      sub.add_option("--out", args->out, "output CSV, one row per estimate")->required();
      estimator::AddFilterOptions(sub, c);
      sub.add_option("--pose-wait-s", c.pose_wait_s, "wait this long (log time) for the step-end pose")
          ->check(util::NonNegative())
          ->capture_default_str();
      return [args] { return RunEstimate(*args); };
    }};

}  // namespace
