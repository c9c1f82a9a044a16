// Recording file names: format, padding, parts, bad rig ids.
#include "recording/recording_path.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace rockex::recording {
namespace {

TEST(RecordingFileName, FormatsUtcTimeAndPaddedEpisode) {
  // 2024-03-05 07:08:09 UTC
  const auto t = std::chrono::system_clock::time_point(std::chrono::seconds(1709622489));
  EXPECT_EQ(RecordingFileName("/data/rec", "rig1", t, 7), "/data/rec/rig1_20240305-070809_ep0007.mcap");
  EXPECT_EQ(RecordingFileName("/data/rec/", "rig1", t, 12345, 3), "/data/rec/rig1_20240305-070809_ep12345_p03.mcap");
  EXPECT_EQ(RecordingFileName("", "r-2.a", t, 0), "r-2.a_20240305-070809_ep0000.mcap");
}

TEST(RecordingFileName, RejectsUnsafeRigIds) {
  const auto t = std::chrono::system_clock::time_point{};
  EXPECT_THROW(RecordingFileName("/d", "", t, 1), std::invalid_argument);
  EXPECT_THROW(RecordingFileName("/d", "rig/1", t, 1), std::invalid_argument);
  EXPECT_THROW(RecordingFileName("/d", "rig 1", t, 1), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::recording
