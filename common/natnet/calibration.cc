// Mocap-to-world calibration and its config format.
#include "natnet/calibration.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "util/quote.h"

namespace rockex::natnet {
namespace {

constexpr double kQuaternionNormTolerance = 1e-3;
constexpr double kMatrixTolerance = 1e-6;

std::string_view Trim(std::string_view s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string_view::npos) return {};
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

std::vector<double> ParseNumbers(std::string_view value, std::size_t expected, int line, std::string_view key) {
  std::vector<double> numbers;
  std::string token;
  std::string text(value);
  for (char& c : text) {
    if (c == ',') c = ' ';
  }
  std::istringstream stream(text);
  while (stream >> token) {
    double v = 0.0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
    if (ec != std::errc() || end != token.data() + token.size() || !std::isfinite(v)) {
      throw std::invalid_argument("calibration line " + std::to_string(line) + ": " + util::QuotePrefix(token) +
                                  " is not a finite number");
    }
    numbers.push_back(v);
  }
  if (numbers.size() != expected) {
    throw std::invalid_argument("calibration line " + std::to_string(line) + ": " + std::string(key) + " needs " +
                                std::to_string(expected) + " numbers, got " + std::to_string(numbers.size()));
  }
  return numbers;
}

}  // namespace

Calibration::Calibration() : rotation_(Eigen::Quaterniond::Identity()), translation_m_(Eigen::Vector3d::Zero()) {}

Calibration::Calibration(const Eigen::Quaterniond& rotation_world_from_mocap, const Eigen::Vector3d& translation_m)
    : rotation_(rotation_world_from_mocap), translation_m_(translation_m) {
  const double norm = rotation_.norm();
  if (!std::isfinite(norm) || std::abs(norm - 1.0) > kQuaternionNormTolerance) {
    throw std::invalid_argument("Calibration: rotation quaternion norm must be within 1e-3 of 1, got " +
                                std::to_string(norm));
  }
  if (!translation_m_.allFinite()) throw std::invalid_argument("Calibration: translation must be finite");
  rotation_.normalize();
}

Calibration Calibration::MotiveYUp() {
  return Calibration(Eigen::Quaterniond(Eigen::AngleAxisd(M_PI / 2.0, Eigen::Vector3d::UnitX())),
                     Eigen::Vector3d::Zero());
}

Eigen::Vector3d Calibration::PointToWorld(const Eigen::Vector3d& p_mocap_m) const {
  return rotation_ * p_mocap_m + translation_m_;
}

Eigen::Vector3d Calibration::PointToMocap(const Eigen::Vector3d& p_world_m) const {
  return rotation_.conjugate() * (p_world_m - translation_m_);
}

PlanarPose Calibration::ProjectToPlane(const MocapPose& pose) const {
  const Eigen::Vector3d p = PointToWorld(pose.position_m);
  PlanarPose out;
  out.x_m = p.x();
  out.z_m = p.z();
  const double norm = pose.orientation.norm();
  if (!(norm > 0.0)) return out;  // zero or NaN quaternion: theta 0 (callers validate first)
  const Eigen::Quaterniond q_world = rotation_ * Eigen::Quaterniond(pose.orientation.coeffs() / norm);
  const Eigen::Vector3d body_x = q_world * Eigen::Vector3d::UnitX();
  out.theta_rad = std::atan2(body_x.z(), body_x.x());
  return out;
}

MocapPose Calibration::PlanarToMocap(const PlanarPose& pose, double y_world_m) const {
  MocapPose out;
  out.position_m = PointToMocap(Eigen::Vector3d(pose.x_m, y_world_m, pose.z_m));
  const Eigen::Quaterniond q_world(std::cos(pose.theta_rad / 2.0), 0.0, -std::sin(pose.theta_rad / 2.0), 0.0);
  out.orientation = (rotation_.conjugate() * q_world).normalized();
  return out;
}

Calibration ParseCalibration(std::string_view text) {
  std::map<std::string, std::pair<std::string, int>> entries;
  int line_number = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const std::size_t eol = text.find('\n', pos);
    std::string_view line = text.substr(pos, eol == std::string_view::npos ? std::string_view::npos : eol - pos);
    ++line_number;
    pos = eol == std::string_view::npos ? text.size() + 1 : eol + 1;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    line = Trim(line);
    if (line.empty()) continue;
    const auto eq = line.find('=');
    if (eq == std::string_view::npos) {
      throw std::invalid_argument("calibration line " + std::to_string(line_number) + ": expected 'key = value'");
    }
    const std::string key(Trim(line.substr(0, eq)));
    const std::string value(Trim(line.substr(eq + 1)));
    if (key != "preset" && key != "rotation_wxyz" && key != "rotation_matrix" && key != "translation_m") {
      throw std::invalid_argument("calibration line " + std::to_string(line_number) + ": unknown key " + util::QuotePrefix(key));
    }
    if (!entries.emplace(key, std::make_pair(value, line_number)).second) {
      throw std::invalid_argument("calibration line " + std::to_string(line_number) + ": repeated key " + util::QuotePrefix(key));
    }
  }

  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
  if (auto it = entries.find("preset"); it != entries.end()) {
    if (it->second.first == "motive_y_up") {
      rotation = Calibration::MotiveYUp().rotation();
    } else if (it->second.first != "identity" && it->second.first != "motive_z_up") {
      throw std::invalid_argument("calibration line " + std::to_string(it->second.second) + ": unknown preset " +
                                  util::QuotePrefix(it->second.first) + " (motive_y_up, motive_z_up, identity)");
    }
  }
  const auto quat_it = entries.find("rotation_wxyz");
  const auto matrix_it = entries.find("rotation_matrix");
  if (quat_it != entries.end() && matrix_it != entries.end()) {
    throw std::invalid_argument("calibration: give rotation_wxyz or rotation_matrix, not both");
  }
  if (quat_it != entries.end()) {
    const auto q = ParseNumbers(quat_it->second.first, 4, quat_it->second.second, "rotation_wxyz");
    rotation = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
    if (std::abs(rotation.norm() - 1.0) > kQuaternionNormTolerance) {
      throw std::invalid_argument("calibration line " + std::to_string(quat_it->second.second) +
                                  ": rotation_wxyz must be a unit quaternion (norm " +
                                  std::to_string(rotation.norm()) + ")");
    }
  }
  if (matrix_it != entries.end()) {
    const auto r = ParseNumbers(matrix_it->second.first, 9, matrix_it->second.second, "rotation_matrix");
    Eigen::Matrix3d m;
    m << r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8];
    const double orthogonality = (m * m.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
    if (orthogonality > kMatrixTolerance || std::abs(m.determinant() - 1.0) > kMatrixTolerance) {
      throw std::invalid_argument("calibration line " + std::to_string(matrix_it->second.second) +
                                  ": rotation_matrix must be orthonormal with determinant +1");
    }
    rotation = Eigen::Quaterniond(m);
  }
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();
  if (auto it = entries.find("translation_m"); it != entries.end()) {
    const auto t = ParseNumbers(it->second.first, 3, it->second.second, "translation_m");
    translation = Eigen::Vector3d(t[0], t[1], t[2]);
  }
  return Calibration(rotation, translation);
}

Calibration LoadCalibrationFile(const std::string& path) {
  // An ifstream opens a directory and reads it as empty: the identity calibration.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw std::invalid_argument("calibration file '" + path + "' is a directory");
  }
  std::ifstream file(path);
  if (!file) throw std::invalid_argument("cannot read calibration file '" + path + "'");
  std::stringstream buffer;
  buffer << file.rdbuf();
  try {
    return ParseCalibration(buffer.str());
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

std::string FormatCalibration(const Calibration& calibration) {
  const auto& q = calibration.rotation();
  const auto& t = calibration.translation_m();
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer),
                "# rockex mocap-to-world calibration: p_world = R * p_mocap + t\n"
                "rotation_wxyz = %.17g %.17g %.17g %.17g\ntranslation_m = %.17g %.17g %.17g\n",
                q.w(), q.x(), q.y(), q.z(), t.x(), t.y(), t.z());
  return buffer;
}

}  // namespace rockex::natnet
