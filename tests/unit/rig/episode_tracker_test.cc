// The episode rules every service applies (rig/episode_tracker.h).
#include "rig/episode_tracker.h"

#include <gtest/gtest.h>

namespace rockex::rig {
namespace {

EpisodeEvent Begin(uint32_t episode, int64_t stamp_ns) {
  EpisodeEvent e;
  e.episode = episode;
  e.kind = EpisodeEventKind::kBegin;
  e.stamp_ns = stamp_ns;
  return e;
}
EpisodeEvent End(uint32_t episode, int64_t stamp_ns = 0) {
  EpisodeEvent e = Begin(episode, stamp_ns);
  e.kind = EpisodeEventKind::kEnd;
  return e;
}

TEST(EpisodeTracker, NoEpisodeBeforeTheFirstBegin) {
  EpisodeTracker t;
  EXPECT_FALSE(t.has_episode());
  EXPECT_FALSE(t.active());
  EXPECT_FALSE(t.InEpisode(0));
  EXPECT_EQ(t.episode(), 0u);
}

TEST(EpisodeTracker, BeginThenEndInOrder) {
  EpisodeTracker t;
  EXPECT_EQ(t.OnEvent(Begin(3, 1000)), EpisodeChange::kBegun);
  EXPECT_TRUE(t.active());
  EXPECT_EQ(t.episode(), 3u);
  EXPECT_EQ(t.begin_stamp_ns(), 1000);
  EXPECT_EQ(t.OnEvent(End(3)), EpisodeChange::kEnded);
  EXPECT_FALSE(t.active());
  EXPECT_TRUE(t.ended());
  EXPECT_EQ(t.episode(), 3u);  // still the current one: its stamps still sort samples
  EXPECT_EQ(t.OnEvent(End(3)), EpisodeChange::kRepeat);  // a campaign's END, then its quiesce's
  EXPECT_EQ(t.OnEvent(Begin(4, 2000)), EpisodeChange::kBegun);
  EXPECT_EQ(t.counts(), (EpisodeCounts{2, 1, 1, 0, 0}));
}

// Transient-local history and a second publisher repeat a BEGIN.
TEST(EpisodeTracker, ARepeatedBeginChangesNothing) {
  EpisodeTracker t;
  t.OnEvent(Begin(2, 500));
  EXPECT_EQ(t.OnEvent(Begin(2, 500)), EpisodeChange::kRepeat);
  EXPECT_EQ(t.OnEvent(Begin(2, 900)), EpisodeChange::kRepeat);  // another publisher, same reset
  EXPECT_EQ(t.begin_stamp_ns(), 500);
  t.OnEvent(End(2));
  EXPECT_EQ(t.OnEvent(Begin(2, 500)), EpisodeChange::kRepeat);  // the ended episode's BEGIN again
  EXPECT_FALSE(t.active());
  EXPECT_EQ(t.counts().repeats, 3u);
}

// A campaign's END of k can overtake rig_sim's BEGIN of k (two writers).
TEST(EpisodeTracker, ABeginAfterItsEndDoesNotBegin) {
  EpisodeTracker t;
  t.OnEvent(Begin(1, 100));
  EXPECT_EQ(t.OnEvent(End(2)), EpisodeChange::kEndBeforeBegin);
  EXPECT_TRUE(t.active());  // 1 goes on
  EXPECT_EQ(t.OnEvent(Begin(2, 200)), EpisodeChange::kLateBegin);
  EXPECT_EQ(t.episode(), 1u);
  EXPECT_EQ(t.begin_stamp_ns(), 100);
  EXPECT_EQ(t.OnEvent(Begin(3, 300)), EpisodeChange::kBegun);
  EXPECT_EQ(t.counts().ends_before_begin, 1u);
  EXPECT_EQ(t.counts().late_begins, 1u);
}

// A late joiner gets one writer's history, then the other's.
TEST(EpisodeTracker, ALateJoinerWithTheEndsFirstBeginsOnlyTheOpenEpisode) {
  EpisodeTracker t;
  for (uint32_t k : {3u, 4u, 5u}) EXPECT_EQ(t.OnEvent(End(k)), EpisodeChange::kEndBeforeBegin);
  EXPECT_EQ(t.OnEvent(Begin(3, 300)), EpisodeChange::kLateBegin);
  EXPECT_EQ(t.OnEvent(Begin(4, 400)), EpisodeChange::kLateBegin);
  EXPECT_EQ(t.OnEvent(Begin(5, 500)), EpisodeChange::kLateBegin);
  EXPECT_FALSE(t.has_episode());
  EXPECT_EQ(t.OnEvent(Begin(6, 600)), EpisodeChange::kBegun);
  EXPECT_TRUE(t.active());
}

// Numbers are reused by a later campaign, once another episode has begun
// (the early ENDs are forgotten at a BEGIN); never twice in a row.
TEST(EpisodeTracker, NumbersMayBeReusedAfterAnotherEpisode) {
  EpisodeTracker t;
  t.OnEvent(End(0));
  EXPECT_EQ(t.OnEvent(Begin(0, 10)), EpisodeChange::kLateBegin);
  EXPECT_EQ(t.OnEvent(Begin(1, 20)), EpisodeChange::kBegun);
  t.OnEvent(End(1));
  EXPECT_EQ(t.OnEvent(Begin(0, 30)), EpisodeChange::kBegun);  // 0's early END is forgotten
  t.OnEvent(End(0));
  EXPECT_EQ(t.OnEvent(Begin(0, 31)), EpisodeChange::kRepeat);  // the ended number again: not begun
  EXPECT_FALSE(t.active());
  EXPECT_EQ(t.begin_stamp_ns(), 30);
}

TEST(EpisodeTracker, OnlyTheLatestEarlyEndsAreRemembered) {
  EpisodeTracker t;
  t.OnEvent(Begin(1000, 1));
  for (uint32_t k = 0; k < EpisodeTracker::kRememberedEnds + 1; ++k) t.OnEvent(End(k));
  EXPECT_EQ(t.OnEvent(Begin(0, 2)), EpisodeChange::kBegun);  // the oldest was forgotten
  EXPECT_EQ(t.episode(), 0u);
}

// The reset's own frame is stamped like the BEGIN and may come first (by
// the mocap path); frames stamped before the BEGIN are the last scene's,
// whenever they arrive. The rig clock steps at a reset: 1 ms on rig_sim.
TEST(EpisodeTracker, SamplesBelongByStampNotByArrival) {
  EpisodeTracker t;
  t.OnEvent(Begin(1, 1'000'000));
  const int64_t reset_ns = 5'000'000;
  const int64_t last_old_frame_ns = reset_ns - 1'000'000;
  t.OnEvent(Begin(2, reset_ns));
  EXPECT_TRUE(t.InEpisode(reset_ns));
  EXPECT_TRUE(t.InEpisode(reset_ns + 1));
  EXPECT_FALSE(t.InEpisode(last_old_frame_ns));
  EXPECT_FALSE(t.InEpisode(reset_ns - 1));
  t.OnEvent(End(2));
  EXPECT_TRUE(t.InEpisode(reset_ns + 10));  // ended, still the current scene's stamps
}

TEST(EpisodeTracker, AnUnstampedBeginTakesEveryStamp) {
  EpisodeTracker t;
  t.OnEvent(Begin(7, 0));
  EXPECT_TRUE(t.InEpisode(0));
  EXPECT_TRUE(t.InEpisode(123));
}

TEST(EpisodeTracker, StartBeginsWhateverCameBefore) {
  EpisodeTracker t;
  t.OnEvent(End(1));
  t.Start(1, 0);
  EXPECT_TRUE(t.active());
  EXPECT_EQ(t.OnEvent(End(1)), EpisodeChange::kEnded);
}

}  // namespace
}  // namespace rockex::rig
