// The episode rules of episode_tracker.h.
#include "rig/episode_tracker.h"

#include <algorithm>

namespace rockex::rig {

const char* ToString(EpisodeChange change) {
  switch (change) {
    case EpisodeChange::kBegun: return "begun";
    case EpisodeChange::kEnded: return "ended";
    case EpisodeChange::kRepeat: return "repeat";
    case EpisodeChange::kEndBeforeBegin: return "end before begin";
    case EpisodeChange::kLateBegin: return "late begin";
  }
  return "?";
}

bool EpisodeTracker::RememberedEnded(uint32_t episode) const {
  return std::find(ended_early_.begin(), ended_early_.end(), episode) != ended_early_.end();
}

void EpisodeTracker::Start(uint32_t episode, int64_t begin_stamp_ns) {
  has_episode_ = true;
  episode_ = episode;
  begin_ns_ = begin_stamp_ns;
  ended_ = false;
  ended_early_.clear();
  ++counts_.begun;
}

EpisodeChange EpisodeTracker::OnEvent(const EpisodeEvent& event) {
  const bool current = has_episode_ && event.episode == episode_;
  if (event.begin()) {
    if (current) {
      ++counts_.repeats;
      return EpisodeChange::kRepeat;
    }
    if (!current && RememberedEnded(event.episode)) {
      ++counts_.late_begins;
      return EpisodeChange::kLateBegin;
    }
    Start(event.episode, event.stamp_ns);
    return EpisodeChange::kBegun;
  }
  if (current) {
    if (ended_) {
      ++counts_.repeats;
      return EpisodeChange::kRepeat;
    }
    ended_ = true;
    ++counts_.ended;
    return EpisodeChange::kEnded;
  }
  ++counts_.ends_before_begin;
  if (!RememberedEnded(event.episode)) {
    ended_early_.push_back(event.episode);
    if (ended_early_.size() > kRememberedEnds) ended_early_.pop_front();
  }
  return EpisodeChange::kEndBeforeBegin;
}

}  // namespace rockex::rig
