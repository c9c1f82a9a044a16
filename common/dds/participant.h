// A DDS domain participant: domain id and Cyclone configuration from flags
// or the environment (CYCLONEDDS_URI).
#pragma once

#include <string>

#include "dds/entity.h"

namespace rockex::dds {

class Participant {
 public:
  // `config` is a Cyclone configuration: inline XML, a file URI
  // ("file:///etc/rockex/cyclone.xml") or a plain path to an existing file.
  // Empty: Cyclone's defaults or CYCLONEDDS_URI. Throws ConfigError when the
  // configuration cannot be used, DdsError on other failures.
  explicit Participant(int domain_id = 0, const std::string& config = {});
  dds_entity_t get() const { return participant_.get(); }
  int domain_id() const { return domain_id_; }

 private:
  int domain_id_;
  Entity participant_;
};

}  // namespace rockex::dds
