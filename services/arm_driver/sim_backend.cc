// rig_sim backend over DDS.
#include "services/arm_driver/sim_backend.h"

namespace rockex::arm_driver {

SimBackend::SimBackend(const dds::Participant& p, const std::string& partition)
    : writer_(p, partition, dds::profile::Command()), reader_(p, partition, dds::profile::Sensor(64)) {}

void SimBackend::Send(const ArmSetpoint& sp) {
  rockex_ArmSetpoint s{};
  s.seq = sp.seq;
  s.x_m = sp.pose.x_m;
  s.z_m = sp.pose.z_m;
  s.theta_rad = sp.pose.theta_rad;
  s.vx_mps = sp.velocity.vx_mps;
  s.vz_mps = sp.velocity.vz_mps;
  s.omega_radps = sp.velocity.omega_radps;
  s.dt_s = sp.dt_s;
  s.last = sp.last;
  writer_.Write(s);
}

std::vector<ArmFeedback> SimBackend::Receive(std::chrono::nanoseconds timeout) {
  if (timeout.count() > 0) reader_.WaitForData(timeout);
  std::vector<ArmFeedback> out;
  for (auto& f : reader_.TakeValid()) {
    out.push_back(ArmFeedback{f->seq, f->stamp_ns, ArmPose{f->x_m, f->z_m, f->theta_rad}, f->fault, f->reason});
  }
  return out;
}

}  // namespace rockex::arm_driver
