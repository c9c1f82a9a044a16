// The rig_sim backend: ArmSetpoint out, ArmFeedback in, on the rig
// partition over DDS (lock-step protocol in arm_backend.h). ArmSetpoint uses
// profile::Command (reliable, keep-last 16), ArmFeedback profile::Sensor.
#pragma once

#include <string>

#include "dds/endpoint.h"
#include "dds/types.h"
#include "services/arm_driver/arm_backend.h"

namespace rockex::arm_driver {

class SimBackend : public ArmBackend {
 public:
  // Throws dds::DdsError when the endpoints cannot be created.
  SimBackend(const dds::Participant& participant, const std::string& partition);

  std::string name() const override { return "sim"; }
  bool lock_step() const override { return true; }
  void Send(const ArmSetpoint& setpoint) override;
  std::vector<ArmFeedback> Receive(std::chrono::nanoseconds timeout) override;
  bool connected() const override { return writer_.MatchedReaders() > 0; }

 private:
  dds::Writer<rockex_ArmSetpoint> writer_;
  dds::Reader<rockex_ArmFeedback> reader_;
};

}  // namespace rockex::arm_driver
