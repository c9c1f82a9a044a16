#include "services/recorder/rig_topics.h"

#include "dds/raw.h"
#include "dds/sample.h"
#include "dds/types.h"

namespace rockex::recorder {

std::optional<EpisodeMark> ParseEpisodeMark(std::span<const uint8_t> cdr) {
  dds::Owned<rockex_EpisodeEvent> ev;
  std::string why;
  if (!dds::DecodeCdr(cdr, ev, &why)) return std::nullopt;
  EpisodeMark m;
  m.episode = ev->episode;
  if (ev->kind == rockex_EPISODE_BEGIN) {
    m.kind = EpisodeMark::Kind::kBegin;
  } else if (ev->kind == rockex_EPISODE_END) {
    m.kind = EpisodeMark::Kind::kEnd;
  } else {
    return std::nullopt;
  }
  return m;
}

}  // namespace rockex::recorder
