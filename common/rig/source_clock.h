// Puts a hardware source's own timestamps (the UR controller's `timestamp`,
// Motive's camera clock) onto the rig clock of a real rig, the host's
// CLOCK_REALTIME in ns (synchronised across hosts by NTP/PTP), so that the
// arm's and the mocap's stamps can be compared (docs/architecture.md: every
// stamp is rig clock).
//
//   offset = min over samples of (received_rig_ns - source_ns)
//   rig_ns(source_ns) = source_ns + offset
//
// The minimum is the sample that crossed the link fastest: its delay is the
// link's floor, which the offset then includes as a constant (microseconds on
// a direct cable), while every slower sample's extra delay is not counted.
// The source's clock restarting (a stamp more than `restart_s` older than the
// newest) starts over. Drift between the clocks is not modelled: the offset
// only ever decreases, so a source clock running slow by r shows as a growing
// lag of r * elapsed; below 1e-5 on the hardware we know of (< 36 ms/hour).
#pragma once

#include <cstdint>
#include <limits>

namespace rockex::rig {

class SourceClock {
 public:
  explicit SourceClock(double restart_s = 1.0) : restart_ns_(static_cast<int64_t>(restart_s * 1e9)) {}

  // The rig time of `source_ns` (a source stamp), learning from the fact
  // that a message stamped `sample_source_ns` by the source was received at
  // `received_rig_ns` (often the same message: sample_source_ns = source_ns).
  int64_t ToRig(int64_t source_ns, int64_t sample_source_ns, int64_t received_rig_ns) {
    if (have_ && sample_source_ns < newest_source_ns_ - restart_ns_) have_ = false;  // the source restarted
    const int64_t offset = received_rig_ns - sample_source_ns;
    if (!have_ || offset < offset_ns_) offset_ns_ = offset;
    if (!have_ || sample_source_ns > newest_source_ns_) newest_source_ns_ = sample_source_ns;
    have_ = true;
    return source_ns + offset_ns_;
  }
  int64_t ToRig(int64_t source_ns, int64_t received_rig_ns) { return ToRig(source_ns, source_ns, received_rig_ns); }

  bool synced() const { return have_; }
  int64_t offset_ns() const { return offset_ns_; }
  void Reset() { have_ = false; }

 private:
  int64_t restart_ns_;
  bool have_ = false;
  int64_t offset_ns_ = 0;
  int64_t newest_source_ns_ = std::numeric_limits<int64_t>::min();
};

}  // namespace rockex::rig
