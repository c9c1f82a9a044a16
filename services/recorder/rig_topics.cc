#include "services/recorder/rig_topics.h"

#include "dds/raw.h"
#include "dds/rig_convert.h"
#include "dds/sample.h"
#include "dds/types.h"

namespace rockex::recorder {

std::optional<rig::EpisodeEvent> ParseEpisodeEvent(std::span<const uint8_t> cdr) {
  dds::Owned<rockex_EpisodeEvent> ev;
  std::string why;
  if (!dds::DecodeCdr(cdr, ev, &why)) return std::nullopt;
  return dds::FromDds(*ev, why);
}

}  // namespace rockex::recorder
