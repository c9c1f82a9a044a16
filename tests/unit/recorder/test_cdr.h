// Test helper: CDR bytes (XCDR1 little-endian encapsulation header + payload,
// as Cyclone writes our @final types) of an idlc sample, without a network.
#pragma once

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <cstdint>
#include <vector>

#include "dds/types.h"

namespace rockex::recorder::test {

template <class T>
std::vector<uint8_t> EncodeCdr(const T& sample) {
  dds_ostream_t os;
  dds_ostream_init(&os, 0, 1);
  dds_stream_write(&os, reinterpret_cast<const char*>(&sample), dds::TopicTraits<T>::Descriptor()->m_ops);
  std::vector<uint8_t> out{0x00, 0x01, 0x00, 0x00};
  out.insert(out.end(), os.m_buffer, os.m_buffer + os.m_index);
  dds_ostream_fini(&os);
  return out;
}

}  // namespace rockex::recorder::test
