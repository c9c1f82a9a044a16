// Which episode a rig is in, from its EpisodeEvents as one reader receives
// them: the one set of rules every service and tool applies (the estimator,
// the optimizer, the recorder's file rotation, the dataset extractor, the
// CLI's rig session). Pure: no DDS, no clock, no I/O.
//
// Why rules are needed: a rig's BEGINs come from rig_sim (one per reset, in
// order) and its ENDs from whoever drives the rig (a campaign, collect), so
// the two kinds arrive in either order; transient-local history repeats
// them to a late joiner, one writer's history after the other's.
//
// Rules (an episode is identified by its number; OnEvent says which applied):
//  - kBegun: a BEGIN of a number other than the current one, and not
//    remembered as ended, makes it current (not ended, begin stamp = the
//    BEGIN's). Every kBegun forgets the remembered early ENDs: BEGINs come
//    from one writer in order, so once one begins, no late BEGIN of an
//    earlier episode can follow, and numbers may be reused after it (a
//    later campaign numbers its trials from 1 again).
//  - kRepeat: a BEGIN of the current number, ended or not (another
//    publisher announcing the same reset, transient-local history; a number
//    is not begun twice in a row), an END of the current episode once it
//    has ended. Nothing changes.
//  - kEnded: the first END of the current episode: it has ended (it stays
//    current: its begin stamp still tells its samples from older ones).
//  - kEndBeforeBegin: an END of a number that is not current: remembered
//    (the 64 latest), so that its BEGIN, if it comes later, is late.
//  - kLateBegin: a BEGIN of a number remembered as ended: the episode was
//    over before it began here; it does not begin. (A campaign's END of k
//    can overtake rig_sim's BEGIN of k; starting k then would move the arm
//    while the campaign resets the rig.)
// Repeats, late BEGINs and early ENDs are counted (counts()).
//
// Which samples belong to the current episode: those stamped at or after
// its BEGIN (InEpisode; the reset's own frame, stamped like the BEGIN,
// belongs to it and may arrive before it, by another path). A frame or
// bucket state stamped before the BEGIN is the previous scene's, whenever
// it arrives. An unstamped BEGIN (stamp 0) takes every stamp.
#pragma once

#include <cstdint>
#include <deque>

#include "rig/messages.h"

namespace rockex::rig {

enum class EpisodeChange { kBegun, kEnded, kRepeat, kEndBeforeBegin, kLateBegin };
// "begun", "ended", "repeat", "end before begin", "late begin"
const char* ToString(EpisodeChange change);

struct EpisodeCounts {
  uint64_t begun = 0;
  uint64_t ended = 0;
  uint64_t repeats = 0;
  uint64_t ends_before_begin = 0;
  uint64_t late_begins = 0;
  bool operator==(const EpisodeCounts&) const = default;
};

class EpisodeTracker {
 public:
  static constexpr std::size_t kRememberedEnds = 64;

  EpisodeChange OnEvent(const EpisodeEvent& event);
  // Makes `episode` current now, begun at `begin_stamp_ns`, whatever came
  // before (an operator's start without a BEGIN: the optimizer's --start).
  void Start(uint32_t episode, int64_t begin_stamp_ns);

  bool has_episode() const { return has_episode_; }
  uint32_t episode() const { return episode_; }           // 0 before the first
  int64_t begin_stamp_ns() const { return begin_ns_; }    // of the current episode; 0 before the first
  bool ended() const { return ended_; }
  bool active() const { return has_episode_ && !ended_; }  // begun and not ended
  // A sample stamped `stamp_ns` (rig clock) is the current episode's.
  bool InEpisode(int64_t stamp_ns) const { return has_episode_ && stamp_ns >= begin_ns_; }
  const EpisodeCounts& counts() const { return counts_; }

 private:
  bool RememberedEnded(uint32_t episode) const;

  bool has_episode_ = false;
  uint32_t episode_ = 0;
  int64_t begin_ns_ = 0;
  bool ended_ = false;
  std::deque<uint32_t> ended_early_;  // oldest first
  EpisodeCounts counts_;
};

}  // namespace rockex::rig
