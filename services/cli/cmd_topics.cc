// rockex-cli-requires: rockex_dds
// `rockex topics`: the rockex topics and partitions seen on the domain, with
// their writers and readers, as `ros2 topic list -v` does; and the pairs of
// them that can never match because the reader asks for more durability or
// reliability than the writer offers (one note line each).
#include <dds/dds.h>

#include <iomanip>
#include <iostream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "dds/error.h"
#include "dds/participant.h"

namespace {
using namespace rockex;

struct TopicsOptions {
  double wait_s = 1.5;
  bool json = false;
  bool all = false;
};

// The QoS of one endpoint that decides whether a reader and a writer match
// (DDS request/offer: the reader may ask for no more than the writer offers).
struct EndpointQos {
  dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
  dds_reliability_kind_t reliability = DDS_RELIABILITY_BEST_EFFORT;
};

struct Seen {
  std::string type;
  int writers = 0;
  int readers = 0;
  std::vector<EndpointQos> writer_qos, reader_qos;
};

const char* DurabilityName(dds_durability_kind_t k) {
  switch (k) {
    case DDS_DURABILITY_VOLATILE: return "volatile";
    case DDS_DURABILITY_TRANSIENT_LOCAL: return "transient-local";
    case DDS_DURABILITY_TRANSIENT: return "transient";
    case DDS_DURABILITY_PERSISTENT: return "persistent";
  }
  return "?";
}

// Reader/writer pairs of `s` that never match, as "<n> reader(s) ... " notes.
std::vector<std::string> Mismatches(const Seen& s) {
  std::map<std::string, int> notes;
  for (const auto& r : s.reader_qos) {
    for (const auto& w : s.writer_qos) {
      if (r.durability > w.durability) {
        ++notes[std::string("a reader asks for ") + DurabilityName(r.durability) + " DURABILITY, a writer offers " +
                DurabilityName(w.durability)];
      } else if (r.reliability == DDS_RELIABILITY_RELIABLE && w.reliability != DDS_RELIABILITY_RELIABLE) {
        ++notes["a reader asks for reliable RELIABILITY, a writer offers best-effort"];
      }
    }
  }
  std::vector<std::string> out;
  for (const auto& [note, pairs] : notes) {
    out.push_back(note + " (" + std::to_string(pairs) +
                  (pairs == 1 ? " pair that never matches)" : " pairs that never match)"));
  }
  return out;
}

void Collect(dds_entity_t reader, bool is_writer, std::map<std::pair<std::string, std::string>, Seen>& seen,
             dds_entity_t participant, bool all) {
  dds_instance_handle_t self = 0;
  dds_get_instance_handle(participant, &self);
  void* samples[256] = {};
  dds_sample_info_t infos[256];
  const dds_return_t n = dds_read(reader, samples, infos, 256, 256);
  for (dds_return_t i = 0; i < n; ++i) {
    if (!infos[i].valid_data || infos[i].instance_state != DDS_IST_ALIVE) continue;
    const auto* ep = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
    if (ep->participant_instance_handle == self) continue;
    const std::string type = ep->type_name ? ep->type_name : "";
    if (!all && type.rfind("rockex::", 0) != 0) continue;
    std::vector<std::string> parts;
    uint32_t np = 0;
    char** ps = nullptr;
    if (ep->qos && dds_qget_partition(ep->qos, &np, &ps)) {
      for (uint32_t k = 0; k < np; ++k) {
        parts.emplace_back(ps[k]);
        dds_free(ps[k]);
      }
      dds_free(ps);
    }
    if (parts.empty()) parts.emplace_back("");
    EndpointQos q;
    if (ep->qos) {
      dds_qget_durability(ep->qos, &q.durability);
      dds_duration_t blocking = 0;
      dds_qget_reliability(ep->qos, &q.reliability, &blocking);
    }
    for (const auto& part : parts) {
      Seen& s = seen[{ep->topic_name, part}];
      s.type = type;
      (is_writer ? s.writers : s.readers) += 1;
      (is_writer ? s.writer_qos : s.reader_qos).push_back(q);
    }
  }
  if (n > 0) dds_return_loan(reader, samples, n);
}

int RunTopics(const TopicsOptions& o, const util::CommonOptions& common) {
  dds::Participant p(common.domain, common.dds_config);
  const dds_entity_t pubs =
      dds::Check(dds_create_reader(p.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr), "builtin reader");
  const dds_entity_t subs =
      dds::Check(dds_create_reader(p.get(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr), "builtin reader");
  std::this_thread::sleep_for(std::chrono::duration<double>(o.wait_s));  // discovery is asynchronous
  std::map<std::pair<std::string, std::string>, Seen> seen;
  Collect(pubs, true, seen, p.get(), o.all);
  Collect(subs, false, seen, p.get(), o.all);
  if (o.json) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& [key, s] : seen) {
      nlohmann::json entry{{"topic", key.first}, {"partition", key.second}, {"type", s.type},
                           {"writers", s.writers}, {"readers", s.readers}};
      const auto bad = Mismatches(s);
      if (!bad.empty()) entry["qos_mismatch"] = bad;
      j.push_back(entry);
    }
    std::cout << j.dump() << "\n";
    return 0;
  }
  std::cout << std::left << std::setw(20) << "TOPIC" << std::setw(16) << "PARTITION" << std::setw(28) << "TYPE"
            << "WRITERS READERS\n";
  for (const auto& [key, s] : seen) {
    std::cout << std::left << std::setw(20) << key.first << std::setw(16) << key.second << std::setw(28) << s.type
              << std::setw(8) << s.writers << s.readers << "\n";
  }
  for (const auto& [key, s] : seen) {
    for (const auto& note : Mismatches(s)) {
      std::cout << "qos mismatch: " << key.first << " in '" << key.second << "': " << note << "\n";
    }
  }
  return 0;
}

const cli::Registrar kTopics{"topics", "list rockex topics on the domain with their writers and readers",
                             [](CLI::App& app, const util::CommonOptions& common) {
                               auto o = std::make_shared<TopicsOptions>();
                               app.add_option("--wait", o->wait_s, "seconds of discovery before listing")
                                   ->capture_default_str();
                               app.add_flag("--json", o->json, "print JSON");
                               app.add_flag("--all", o->all, "include non-rockex topics");
                               return [o, &common] { return RunTopics(*o, common); };
                             }};
}  // namespace
