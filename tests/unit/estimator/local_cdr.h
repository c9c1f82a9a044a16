// The CDR bytes Cyclone itself produces for a sample (local writer ->
// reader on a private domain, dds_takecdr), with the encapsulation header,
// as the recorder stores them.
#pragma once

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "dds/types.h"
#include "process.h"

namespace rockex::estimator::testing {

class LocalCdr {
 public:
  LocalCdr()
      : participant_(dds_create_participant(static_cast<dds_domainid_t>(test::TestDomain()), nullptr, nullptr)) {}
  ~LocalCdr() { dds_delete(participant_); }
  LocalCdr(const LocalCdr&) = delete;
  LocalCdr& operator=(const LocalCdr&) = delete;

  template <class T>
  std::vector<uint8_t> Serialise(const T& sample) {
    const std::string name = dds::TopicTraits<T>::kTopic;
    auto it = endpoints_.find(name);
    if (it == endpoints_.end()) {
      const dds_entity_t topic =
          dds_create_topic(participant_, dds::TopicTraits<T>::Descriptor(), name.c_str(), nullptr, nullptr);
      dds_qos_t* q = dds_create_qos();
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      const dds_entity_t w = dds_create_writer(participant_, topic, q, nullptr);
      const dds_entity_t r = dds_create_reader(participant_, topic, q, nullptr);
      dds_delete_qos(q);
      EXPECT_GT(w, 0);
      EXPECT_GT(r, 0);
      it = endpoints_.emplace(name, std::make_pair(w, r)).first;
    }
    EXPECT_EQ(dds_write(it->second.first, &sample), 0);
    for (int i = 0; i < 2000; ++i) {
      ddsi_serdata* sd = nullptr;
      dds_sample_info_t info;
      if (dds_takecdr(it->second.second, &sd, 1, &info, DDS_ANY_STATE) == 1) {
        std::vector<uint8_t> bytes(ddsi_serdata_size(sd));
        ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
        ddsi_serdata_unref(sd);
        return bytes;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ADD_FAILURE() << "sample not delivered locally";
    return {};
  }

 private:
  dds_entity_t participant_;
  std::map<std::string, std::pair<dds_entity_t, dds_entity_t>> endpoints_;
};

}  // namespace rockex::estimator::testing
