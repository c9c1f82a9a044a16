// Where a recording goes: one MCAP file per episode (and per rotation part
// inside an episode), named so files sort by rig, time and episode.
#pragma once

#include <chrono>
#include <cstdint>
#include <string>
#include <string_view>

namespace rockex::recording {

// "<dir>/<rig_id>_<YYYYmmdd-HHMMSS>_ep<NNNN>.mcap" (UTC start time, episode
// zero-padded to 4 digits or more), with "_p<NN>" before ".mcap" when
// part > 0. Throws std::invalid_argument when rig_id is empty or holds a
// character other than [A-Za-z0-9_.-].
std::string RecordingFileName(std::string_view dir, std::string_view rig_id,
                              std::chrono::system_clock::time_point start, uint32_t episode, uint32_t part = 0);

}  // namespace rockex::recording
