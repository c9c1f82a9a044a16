// rockex-cli-requires: rockex_dds
// `rockex topics`: the rockex topics and partitions seen on the domain, with
// their writers and readers, as `ros2 topic list -v` does.
#include <dds/dds.h>

#include <iomanip>
#include <iostream>
#include <map>
#include <thread>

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

struct Seen {
  std::string type;
  int writers = 0;
  int readers = 0;
};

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
    for (const auto& part : parts) {
      Seen& s = seen[{ep->topic_name, part}];
      s.type = type;
      (is_writer ? s.writers : s.readers) += 1;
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
      j.push_back({{"topic", key.first}, {"partition", key.second}, {"type", s.type}, {"writers", s.writers},
                   {"readers", s.readers}});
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
