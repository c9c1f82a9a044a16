// End-of-step pose selection: closest valid frame within the tolerance.
#include "estimator/pose_selector.h"

#include <gtest/gtest.h>

namespace rockex::estimator {
namespace {

rig::RockPose P(int64_t t_ns, double x, bool valid = true) {
  rig::RockPose p;
  p.stamp_ns = t_ns;
  p.x_m = x;
  p.tracking_valid = valid;
  return p;
}

constexpr int64_t kMs = 1'000'000;

TEST(PoseBuffer, KeepsStampOrderForLateArrivalsAndDropsOutsideTheWindow) {
  PoseBuffer b(100 * kMs);
  b.Add(P(50 * kMs, 0));
  b.Add(P(10 * kMs, 0));  // late arrival goes before
  b.Add(P(30 * kMs, 0));
  ASSERT_EQ(b.poses().size(), 3u);
  EXPECT_EQ(b.poses()[0].stamp_ns, 10 * kMs);
  EXPECT_EQ(b.poses()[2].stamp_ns, 50 * kMs);
  b.Add(P(120 * kMs, 0));  // window: >= 20 ms stays
  ASSERT_EQ(b.poses().size(), 3u);
  EXPECT_EQ(b.poses()[0].stamp_ns, 30 * kMs);
  EXPECT_TRUE(b.HasAtOrAfter(120 * kMs));
  EXPECT_FALSE(b.HasAtOrAfter(121 * kMs));
  EXPECT_THROW(PoseBuffer(0), std::invalid_argument);
}

TEST(SelectStepEndPose, PicksTheClosestWithinToleranceEvenIfEarlier) {
  PoseBuffer b(kMs * 1000);
  b.Add(P(990 * kMs, 1.0));
  b.Add(P(996 * kMs, 2.0));   // 4 ms before
  b.Add(P(1006 * kMs, 3.0));  // 6 ms after: the first at/after, not the closest
  const PoseSelection s = SelectStepEndPose(b, 1000 * kMs, 5 * kMs);
  ASSERT_EQ(s.kind, PoseSelection::Kind::kFound);
  EXPECT_EQ(s.pose->stamp_ns, 996 * kMs);
  EXPECT_DOUBLE_EQ(s.pose->x_m, 2.0);
}

TEST(SelectStepEndPose, InvalidFramesNearTheEndAreTrackingLostAndFarFramesAreNoPose) {
  PoseBuffer b(kMs * 1000);
  b.Add(P(980 * kMs, 1.0));
  b.Add(P(1000 * kMs, 2.0, false));
  EXPECT_EQ(SelectStepEndPose(b, 1000 * kMs, 5 * kMs).kind, PoseSelection::Kind::kTrackingLost);
  EXPECT_EQ(SelectStepEndPose(b, 1100 * kMs, 5 * kMs).kind, PoseSelection::Kind::kNoPose);
  // A valid frame 3 ms away beats the invalid exact one.
  b.Add(P(1003 * kMs, 4.0));
  const PoseSelection s = SelectStepEndPose(b, 1000 * kMs, 5 * kMs);
  ASSERT_EQ(s.kind, PoseSelection::Kind::kFound);
  EXPECT_DOUBLE_EQ(s.pose->x_m, 4.0);
  EXPECT_THROW(SelectStepEndPose(b, 0, -1), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::estimator
