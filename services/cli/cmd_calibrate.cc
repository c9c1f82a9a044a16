// `rockex calibrate`: the mocap-to-world calibration from paired points
// (natnet/calibration_fit.h). The pairs come from a CSV with the header
//   mocap_x,mocap_y,mocap_z,world_x,world_z
// one row per arm pose: the bucket's rigid body position as Motive streams it
// (metres, Motive's axes) and the capture point the arm reported (BucketState
// x_m, z_m; the world's y is 0 on the bucket plane). Prints the residuals
// and writes the calibration file rockex-mocap_bridge --calibration reads.
// rockex-cli-requires: rockex_natnet
#include <cstdio>
#include <fstream>
#include <iostream>
#include <string>

#include "cli/command.h"
#include "natnet/calibration_fit.h"
#include "util/csv.h"

namespace {
using namespace rockex;

int Calibrate(const std::string& pairs_path, const std::string& out_path, double max_rms_m) {
  std::ifstream in(pairs_path);
  if (!in) {
    std::cerr << "rockex calibrate: cannot read " << pairs_path << "\n";
    return 2;
  }
  std::string line;
  std::getline(in, line);
  const auto header = util::SplitCsvLine(line);
  const std::vector<std::string> want{"mocap_x", "mocap_y", "mocap_z", "world_x", "world_z"};
  if (header != want) {
    std::cerr << "rockex calibrate: " << pairs_path << ": header must be mocap_x,mocap_y,mocap_z,world_x,world_z\n";
    return 2;
  }
  std::vector<Eigen::Vector3d> mocap, world;
  int row = 1;
  while (std::getline(in, line)) {
    ++row;
    if (line.empty()) continue;
    const auto cells = util::SplitCsvLine(line);
    double v[5];
    bool ok = cells.size() == 5;
    for (std::size_t i = 0; ok && i < 5; ++i) {
      try {
        std::size_t used = 0;
        v[i] = std::stod(cells[i], &used);
        ok = used == cells[i].size();
      } catch (const std::exception&) {
        ok = false;
      }
    }
    if (!ok) {
      std::cerr << "rockex calibrate: " << pairs_path << " row " << row << ": expected 5 numbers\n";
      return 2;
    }
    mocap.emplace_back(v[0], v[1], v[2]);
    world.emplace_back(v[3], 0.0, v[4]);
  }
  natnet::CalibrationFit fit;
  try {
    fit = natnet::FitCalibration(mocap, world);
  } catch (const std::invalid_argument& e) {
    std::cerr << "rockex calibrate: " << e.what() << "\n";
    return 2;
  }
  std::printf("%zu pairs, residual rms %.4f m, max %.4f m\n", fit.residuals_m.size(), fit.rms_residual_m,
              fit.max_residual_m);
  for (std::size_t i = 0; i < fit.residuals_m.size(); ++i) std::printf("  pair %zu: %.4f m\n", i + 1, fit.residuals_m[i]);
  const std::string text = natnet::FormatCalibration(fit.calibration);
  if (out_path.empty()) {
    std::printf("%s", text.c_str());
  } else {
    std::ofstream(out_path) << text;
    std::printf("wrote %s\n", out_path.c_str());
  }
  if (fit.rms_residual_m > max_rms_m) {
    std::fprintf(stderr, "rockex calibrate: rms residual %.4f m above --max-rms-m %.4f: check the pairs and that the "
                         "rigid body's pivot is at the capture point\n", fit.rms_residual_m, max_rms_m);
    return 1;
  }
  return 0;
}

const rockex::cli::Registrar kCalibrate{
    "calibrate", "fit the mocap-to-world calibration from paired mocap / arm positions",
    [](CLI::App& sub, const rockex::util::CommonOptions&) {
      auto pairs = std::make_shared<std::string>();
      auto out = std::make_shared<std::string>();
      auto max_rms = std::make_shared<double>(0.005);
      sub.add_option("pairs", *pairs, "CSV: mocap_x,mocap_y,mocap_z,world_x,world_z (one row per arm pose)")->required();
      sub.add_option("-o,--out", *out, "write the calibration file here (default: print it)");
      sub.add_option("--max-rms-m", *max_rms, "exit 1 when the rms residual is above this (m)")->capture_default_str();
      return [=] { return Calibrate(*pairs, *out, *max_rms); };
    }};
}  // namespace
