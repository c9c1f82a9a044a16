// TopicTraits<T>: the Cyclone descriptor and the rockex topic name of each
// idlc-generated type (specialised in dds/types.h).
#pragma once

#include <dds/dds.h>

namespace rockex::dds {

template <class T>
struct TopicTraits;  // Descriptor(), kTopic, kTypeName

}  // namespace rockex::dds
