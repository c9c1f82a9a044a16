// Samples as their serialized CDR bytes (with the 4-byte encapsulation
// header), for the recorder and replay: what DDS carried, unchanged, with no
// knowledge of the type beyond its descriptor.
#pragma once

#include <dds/dds.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "dds/entity.h"
#include "dds/participant.h"
#include "dds/qos.h"
#include "dds/sample.h"

namespace rockex::dds {

struct RawSample {
  std::vector<uint8_t> cdr;       // encapsulation header + payload
  int64_t source_timestamp_ns = 0;  // writer's timestamp
  dds_instance_handle_t publication_handle = 0;
  bool valid_data = true;         // false: an instance-state change only (no payload)
};

class RawReader {
 public:
  RawReader(const Participant& p, const dds_topic_descriptor_t* descriptor, const std::string& topic,
            const std::string& partition, const Qos& qos);
  // Takes up to `max` samples.
  std::vector<RawSample> Take(std::size_t max = 256);
  dds_entity_t get() const { return reader_.get(); }
  dds_entity_t condition() const { return condition_.get(); }
  const std::string& topic() const { return topic_; }

 private:
  std::string topic_;
  Entity topic_entity_, subscriber_, reader_, condition_;
};

// Decodes CDR bytes (encapsulation header + payload, XCDR1 or XCDR2, either
// byte order) into `sample` (zeroed, descriptor->m_size bytes), after
// Cyclone's own validation of the bytes against the type: malformed or
// truncated input is `false` with the reason, never a crash. On success the
// caller frees the sample's contents (dds_sample_free ... DDS_FREE_CONTENTS).
bool DecodeCdr(std::span<const uint8_t> cdr, const dds_topic_descriptor_t* descriptor, void* sample,
               std::string* error);

template <class T>
bool DecodeCdr(std::span<const uint8_t> cdr, Owned<T>& out, std::string* error) {
  return DecodeCdr(cdr, TopicTraits<T>::Descriptor(), &*out, error);
}

// Republishes recorded samples of a type known only by its descriptor.
class RawWriter {
 public:
  RawWriter(const Participant& p, const dds_topic_descriptor_t* descriptor, const std::string& topic,
            const std::string& partition, const Qos& qos);
  // Decodes and writes; the wire bytes equal the recorded ones for our
  // @final types. Throws DdsError on malformed bytes or a failed write.
  void Write(std::span<const uint8_t> cdr);
  dds_entity_t get() const { return writer_.get(); }

 private:
  const dds_topic_descriptor_t* descriptor_;
  Entity topic_entity_, publisher_, writer_;
};

}  // namespace rockex::dds
