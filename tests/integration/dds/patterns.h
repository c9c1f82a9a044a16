// Deterministic, non-trivial test values for every rockex DDS type (every
// field set, sequences non-empty), so a round trip can be checked field for
// field by comparing JSON.
#pragma once

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "dds/participant.h"

namespace rockex::test {

// For each type: publish one pattern sample (value `k`) on `partition` and
// give the JSON the receiver must print.
struct TypeCase {
  std::string topic;
  std::function<nlohmann::json(int k)> expected;
  // Creates a writer, waits for `readers` matched readers, writes pattern k.
  std::function<void(const dds::Participant&, const std::string& partition, int k, uint32_t readers)> publish;
  // Creates a reader (returns an opaque poller) that appends received samples' JSON.
  std::function<std::function<void(std::vector<nlohmann::json>&)>(const dds::Participant&, const std::string& partition)>
      subscribe;
};

const std::vector<TypeCase>& AllTypes();

}  // namespace rockex::test
