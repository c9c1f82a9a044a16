// rockex-cli-requires: rockex_gp rockex_control
// `rockex control-map`: the paper's Fig. 7 — the optimal command (phi, dL_b,
// dtheta_b) of eq. 20 over a grid of relative rock positions (x_rb, z_rb),
// theta_r, theta_b and lambda_r held at the training means (or given), from
// a model file, with the same CaptureOptimizer the optimizer service runs.
// Writes control_map.csv and control_map.png.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "cli/command.h"
#include "cli/plot_script.h"
#include "control/optimal_map.h"
#include "gp/model_file.h"
#include "ukf/rock_state.h"

namespace {

using namespace rockex;
namespace fs = std::filesystem;

struct MapArgs {
  std::string model, out = "control_map";
  double x_min = 0.0, x_max = 0.30, z_min = -0.06, z_max = 0.08;
  int nx = 16, nz = 8;
  double theta_r = std::numeric_limits<double>::quiet_NaN();
  double theta_b = std::numeric_limits<double>::quiet_NaN();
  double lambda_r = std::numeric_limits<double>::quiet_NaN();
  control::OptimizerConfig optimizer;
};

std::vector<double> Grid(double lo, double hi, int n) {
  std::vector<double> g(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) g[static_cast<std::size_t>(i)] = n == 1 ? lo : lo + (hi - lo) * i / (n - 1);
  return g;
}

int RunMap(MapArgs a) {
  if (!(a.x_max > a.x_min) || !(a.z_max > a.z_min) || a.nx < 1 || a.nz < 1) {
    throw std::invalid_argument("control-map: need x_min < x_max, z_min < z_max and at least one grid point");
  }
  const gp::LoadedModel loaded = gp::LoadModelFile(a.model);
  const Eigen::VectorXd mean = loaded.model->training_inputs().colwise().mean().transpose();
  if (std::isnan(a.theta_r)) a.theta_r = mean(ukf::kThetaR);
  if (std::isnan(a.theta_b)) a.theta_b = mean(ukf::kThetaB);
  if (std::isnan(a.lambda_r)) a.lambda_r = mean(ukf::kLambdaR);
  control::CaptureOptimizer optimizer(*loaded.model, a.optimizer);
  const auto xs = Grid(a.x_min, a.x_max, a.nx), zs = Grid(a.z_min, a.z_max, a.nz);
  std::fprintf(stderr, "control-map: %d x %d grid, theta_r %.3f rad, theta_b %.3f rad, lambda_r %.3f m (N = %ld)\n",
               a.nx, a.nz, a.theta_r, a.theta_b, a.lambda_r, static_cast<long>(loaded.model->training_size()));
  const auto t0 = std::chrono::steady_clock::now();
  const control::OptimalMap map = control::ComputeOptimalMap(optimizer, xs, zs, a.theta_r, a.theta_b, a.lambda_r);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  fs::create_directories(a.out);
  const fs::path csv = fs::path(a.out) / "control_map.csv";
  std::ofstream f(csv);
  if (!f) throw std::runtime_error("cannot write " + csv.string());
  f << "x_rb,z_rb,theta_r,theta_b,lambda_r,phi,dL_b,dtheta_b,cost,cost_zero_move\n";
  // J of the zero move, for reference: the gain of the optimum is cost_zero_move - cost.
  Eigen::MatrixXd zero(1, gp::kInputDim);
  gp::BatchPrediction p;
  f.precision(9);
  for (std::size_t i = 0; i < zs.size(); ++i) {
    for (std::size_t j = 0; j < xs.size(); ++j) {
      zero << xs[j], zs[i], a.theta_r, a.theta_b, a.lambda_r, 0.0, 0.0, 0.0;
      double j0 = std::numeric_limits<double>::quiet_NaN();
      if (loaded.model->PredictBatch(zero, false, p).ok) {
        j0 = control::CaptureCost(xs[j], zs[i], p.mean.row(0).transpose(), p.variance.row(0).transpose());
      }
      const auto r = static_cast<Eigen::Index>(i), c = static_cast<Eigen::Index>(j);
      f << xs[j] << ',' << zs[i] << ',' << a.theta_r << ',' << a.theta_b << ',' << a.lambda_r << ','
        << map.phi_rad(r, c) << ',' << map.dl_m(r, c) << ',' << map.dtheta_rad(r, c) << ',' << map.cost(r, c) << ','
        << j0 << '\n';
    }
  }
  f.close();
  const int points = a.nx * a.nz;
  std::fprintf(stderr, "control-map: %d points in %.2f s (%.1f ms each), %ld model calls (%.2f per point), %d failed\n",
               points, wall_s, 1e3 * wall_s / points, map.predict_calls,
               static_cast<double>(map.predict_calls) / points, map.failures);
  std::printf("%s\n", csv.string().c_str());
  if (cli::RunPlotScript("control-map", "control_map_plot.py", {csv.string(), (fs::path(a.out) / "control_map.png").string()})) {
    std::printf("%s\n", (fs::path(a.out) / "control_map.png").string().c_str());
  }
  return map.failures == 0 ? 0 : 1;
}

const cli::Registrar kRegistrar(
    "control-map", "paper Fig. 7: optimal bucket command over a grid of rock positions (CSV + PNG)",
    [](CLI::App& app, const util::CommonOptions&) -> cli::RunFn {
      auto a = std::make_shared<MapArgs>();
      app.add_option("--model", a->model, "model file (rockex train)")->required();
      app.add_option("--out", a->out, "output directory")->capture_default_str();
      app.add_option("--x-min", a->x_min, "x_rb grid start (m)")->capture_default_str();
      app.add_option("--x-max", a->x_max, "x_rb grid end (m)")->capture_default_str();
      app.add_option("--z-min", a->z_min, "z_rb grid start (m)")->capture_default_str();
      app.add_option("--z-max", a->z_max, "z_rb grid end (m)")->capture_default_str();
      app.add_option("--nx", a->nx, "x_rb grid points")->check(CLI::Range(1, 1000))->capture_default_str();
      app.add_option("--nz", a->nz, "z_rb grid points")->check(CLI::Range(1, 1000))->capture_default_str();
      app.add_option("--theta-r", a->theta_r, "rock angle (rad; default: training mean)");
      app.add_option("--theta-b", a->theta_b, "bucket angle (rad; default: training mean)");
      app.add_option("--lambda", a->lambda_r, "rock length (m; default: training mean)");
      app.add_option("--dl-max", a->optimizer.bounds.dl_max_m, "dL_max (m)")->check(util::Positive())->capture_default_str();
      app.add_option("--phi-min", a->optimizer.bounds.phi_min_rad, "phi lower bound (rad)")->capture_default_str();
      app.add_option("--phi-max", a->optimizer.bounds.phi_max_rad, "phi upper bound (rad)")->capture_default_str();
      app.add_option("--dtheta-min", a->optimizer.bounds.dtheta_min_rad, "dtheta_b lower bound (rad)")->capture_default_str();
      app.add_option("--dtheta-max", a->optimizer.bounds.dtheta_max_rad, "dtheta_b upper bound (rad)")->capture_default_str();
      return [a] { return RunMap(*a); };
    });

}  // namespace
