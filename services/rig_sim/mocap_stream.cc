// The simulated OptiTrack stream (timing rule and noise in mocap_stream.h).
#include "services/rig_sim/mocap_stream.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "natnet/rigid_body_pose.h"

namespace rockex::rig_sim {
namespace {

uint64_t SplitMix64(uint64_t& state) {
  uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Uniform in (0, 1): 53 random bits, never 0 (Box-Muller takes its log).
double Uniform(uint64_t& state) {
  return (static_cast<double>(SplitMix64(state) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

}  // namespace

MocapStream::MocapStream(MocapConfig config) : config_(std::move(config)) {
  if (!(config_.rate_hz > 0.0 && config_.rate_hz <= 10000.0)) {
    throw std::invalid_argument("mocap rate_hz must be in (0, 10000]");
  }
  if (!(config_.noise_m >= 0.0) || !std::isfinite(config_.noise_m)) {
    throw std::invalid_argument("mocap noise_m must be finite and >= 0");
  }
  if (!(config_.noise_rad >= 0.0) || !std::isfinite(config_.noise_rad)) {
    throw std::invalid_argument("mocap noise_rad must be finite and >= 0");
  }
  if (!(config_.dropout_prob >= 0.0 && config_.dropout_prob <= 1.0)) {
    throw std::invalid_argument("mocap dropout_prob must be in [0, 1]");
  }
}

int64_t MocapStream::BoundaryIndex(int64_t t_ns) const {
  // long double: 64-bit mantissa, exact for t * rate up to ~1.8e19.
  const long double x = (static_cast<long double>(t_ns - origin_ns_) + 0.5L) * static_cast<long double>(config_.rate_hz) / 1e9L;
  return static_cast<int64_t>(std::floor(x));
}

void MocapStream::Restart(int64_t now_ns, uint64_t noise_key) {
  noise_key_ = noise_key;
  origin_ns_ = now_ns;
  last_boundary_ = BoundaryIndex(now_ns);
}

std::optional<natnet::Frame> MocapStream::AfterStep(int64_t now_ns, const sim::Pose2& rock) {
  const int64_t b = BoundaryIndex(now_ns);
  if (b <= last_boundary_) return std::nullopt;
  last_boundary_ = b;
  if (now_ns == last_frame_ns_) return std::nullopt;
  return Make(now_ns, rock);
}

std::optional<natnet::Frame> MocapStream::Flush(int64_t now_ns, const sim::Pose2& rock) {
  if (now_ns == last_frame_ns_) return std::nullopt;
  return Make(now_ns, rock);
}

natnet::Frame MocapStream::Make(int64_t now_ns, const sim::Pose2& rock) {
  uint64_t state = config_.seed * 0xD1B54A32D192ED03ULL;
  SplitMix64(state);
  state ^= noise_key_ ^ 0x5851F42D4C957F2DULL;
  SplitMix64(state);
  state ^= static_cast<uint64_t>(now_ns - origin_ns_);
  SplitMix64(state);
  // Box-Muller: two pairs of uniforms give four normals (three used).
  const double u1 = Uniform(state), u2 = Uniform(state), u3 = Uniform(state), u4 = Uniform(state);
  const double r1 = std::sqrt(-2.0 * std::log(u1)), r2 = std::sqrt(-2.0 * std::log(u3));
  const double n_x = r1 * std::cos(2.0 * std::numbers::pi * u2);
  const double n_z = r1 * std::sin(2.0 * std::numbers::pi * u2);
  const double n_theta = r2 * std::cos(2.0 * std::numbers::pi * u4);
  const bool dropped = Uniform(state) < config_.dropout_prob;

  const natnet::PlanarPose measured{rock.x_m + config_.noise_m * n_x, rock.z_m + config_.noise_m * n_z,
                                    rock.theta_rad + config_.noise_rad * n_theta};
  natnet::Frame f;
  f.frame_number = next_frame_number_++;
  f.rigid_bodies.push_back(natnet::ToRigidBody(config_.body_id, measured, config_.calibration, !dropped,
                                               static_cast<float>(config_.noise_m)));
  f.timestamp_s = static_cast<double>(now_ns) / 1e9;
  // Host clock ticks: the rig clock in ns (a 1 GHz tick).
  f.camera_mid_exposure_ticks = static_cast<uint64_t>(now_ns);
  f.camera_data_received_ticks = static_cast<uint64_t>(now_ns);
  f.transmit_ticks = static_cast<uint64_t>(now_ns);
  last_frame_ns_ = now_ns;
  ++counters_.frames;
  if (dropped) ++counters_.dropouts;
  return f;
}

}  // namespace rockex::rig_sim
