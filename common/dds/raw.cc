#include "dds/raw.h"

#include <dds/ddsi/ddsi_cdrstream.h>
#include <dds/ddsi/ddsi_serdata.h>

#include <cstring>

#include "dds/endpoint.h"
#include "dds/error.h"

namespace rockex::dds {

RawReader::RawReader(const Participant& p, const dds_topic_descriptor_t* descriptor, const std::string& topic,
                     const std::string& partition, const Qos& qos)
    : topic_(topic) {
  topic_entity_ = Entity(detail::CreateTopic(p, descriptor, topic));
  subscriber_ = Entity(detail::CreateSubscriber(p, partition));
  reader_ = Entity(Check(dds_create_reader(subscriber_.get(), topic_entity_.get(), qos.get(), nullptr),
                         "creating raw reader for " + topic));
  condition_ = Entity(Check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE), "readcondition"));
}

std::vector<RawSample> RawReader::Take(std::size_t max) {
  std::vector<ddsi_serdata*> sds(max, nullptr);
  std::vector<dds_sample_info_t> infos(max);
  const dds_return_t n = Check(dds_takecdr(reader_.get(), sds.data(), static_cast<uint32_t>(max), infos.data(),
                                           DDS_ANY_STATE),
                               "takecdr on " + topic_);
  std::vector<RawSample> out(static_cast<std::size_t>(n));
  for (dds_return_t i = 0; i < n; ++i) {
    RawSample& s = out[static_cast<std::size_t>(i)];
    s.valid_data = infos[i].valid_data;
    s.source_timestamp_ns = infos[i].source_timestamp;
    s.publication_handle = infos[i].publication_handle;
    if (s.valid_data) {
      const uint32_t size = ddsi_serdata_size(sds[i]);
      s.cdr.resize(size);
      ddsi_serdata_to_ser(sds[i], 0, size, s.cdr.data());
    }
    ddsi_serdata_unref(sds[i]);
  }
  return out;
}

bool DecodeCdr(std::span<const uint8_t> cdr, const dds_topic_descriptor_t* descriptor, void* sample,
               std::string* error) {
  auto fail = [&](const char* why) {
    if (error != nullptr) *error = why;
    return false;
  };
  if (cdr.size() < 4) return fail("shorter than the 4-byte encapsulation header");
  // Encapsulation identifier (big-endian on the wire): 0/1 XCDR1 BE/LE,
  // 6/7 XCDR2 BE/LE, 8/9 XCDR2 delimited, 10/11 XCDR2 parameter list.
  const uint16_t kind = static_cast<uint16_t>((cdr[0] << 8) | cdr[1]);
  uint32_t xcdr;
  bool little;
  switch (kind) {
    case 0x0000: xcdr = 1; little = false; break;
    case 0x0001: xcdr = 1; little = true; break;
    case 0x0006: case 0x0008: case 0x000a: xcdr = 2; little = false; break;
    case 0x0007: case 0x0009: case 0x000b: xcdr = 2; little = true; break;
    default: return fail("unknown CDR encapsulation");
  }
  const bool host_little = (DDSRT_ENDIAN == DDSRT_LITTLE_ENDIAN);
  std::vector<char> payload(cdr.begin() + 4, cdr.end());
  if (payload.size() > UINT32_MAX) return fail("sample too large");
  const uint32_t size = static_cast<uint32_t>(payload.size());
  uint32_t offset = 0;
  if (dds_stream_normalize_data(payload.data(), &offset, size, little != host_little, xcdr, descriptor->m_ops) ==
      nullptr) {
    return fail("CDR bytes do not decode as this type (malformed or truncated)");
  }
  dds_istream_t is;
  dds_istream_init(&is, size, payload.data(), xcdr);
  dds_stream_read(&is, static_cast<char*>(sample), descriptor->m_ops);
  dds_istream_fini(&is);
  return true;
}

RawWriter::RawWriter(const Participant& p, const dds_topic_descriptor_t* descriptor, const std::string& topic,
                     const std::string& partition, const Qos& qos)
    : descriptor_(descriptor) {
  topic_entity_ = Entity(detail::CreateTopic(p, descriptor, topic));
  publisher_ = Entity(detail::CreatePublisher(p, partition));
  writer_ = Entity(Check(dds_create_writer(publisher_.get(), topic_entity_.get(), qos.get(), nullptr),
                         "creating raw writer for " + topic));
}

void RawWriter::Write(std::span<const uint8_t> cdr) {
  std::vector<char> sample(descriptor_->m_size, 0);
  std::string why;
  if (!DecodeCdr(cdr, descriptor_, sample.data(), &why)) throw DdsError(why, DDS_RETCODE_BAD_PARAMETER);
  const dds_return_t rc = dds_write(writer_.get(), sample.data());
  dds_sample_free(sample.data(), descriptor_, DDS_FREE_CONTENTS);
  Check(rc, "write");
}

}  // namespace rockex::dds
