#include "security/policy.h"

#include <cctype>
#include <stdexcept>

namespace rockex::security {
namespace {
const std::vector<std::string> kPredictClient = {"rq/Predict"};
const std::vector<std::string> kPredictReplies = {"rr/Predict", "ModelStatus"};

Grant ModelClient() { return {{"model"}, kPredictClient, kPredictReplies}; }

std::string Escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string DomainsXml(const DomainRange& d, const std::string& indent) {
  return indent + "<domains><id_range><min>" + std::to_string(d.min) + "</min><max>" + std::to_string(d.max) +
         "</max></id_range></domains>\n";
}

std::string Criteria(const char* kind, const std::vector<std::string>& topics, const std::vector<std::string>& partitions) {
  std::string x = std::string("        <") + kind + ">\n          <topics>";
  for (const auto& t : topics) x += "<topic>" + Escape(t) + "</topic>";
  x += "</topics>\n          <partitions>";
  for (const auto& p : partitions) x += "<partition>" + Escape(p) + "</partition>";
  return x + "</partitions>\n        </" + kind + ">\n";
}

bool Matches(const std::string& pattern, const std::string& name) {
  return pattern == "*" || pattern == name;
}
}  // namespace

std::vector<Role> Roles(const std::vector<std::string>& rigs) {
  if (rigs.empty()) throw std::invalid_argument("no rigs given (--rigs rig1,rig2)");
  std::vector<std::string> all_rigs, everything;
  for (const auto& r : rigs) {
    if (r.empty()) throw std::invalid_argument("an empty rig id in --rigs");
    for (char c : r) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-') {
        throw std::invalid_argument("rig id '" + r + "' has a character other than letters, digits, '_' and '-'");
      }
    }
    all_rigs.push_back("rig/" + r);
  }
  everything = all_rigs;
  everything.push_back("model");
  std::vector<Role> roles;
  for (const auto& r : rigs) {
    const std::vector<std::string> part = {"rig/" + r};
    roles.push_back({r + "/rig_sim", "simulates rig " + r + ": arm feedback, ground truth, soil profile, episodes, answers resets",
                     {{part, {"ArmFeedback", "GroundTruth", "SoilProfile", "EpisodeEvent", "rr/SimReset"},
                       {"ArmSetpoint", "rq/SimReset"}}}});
    roles.push_back({r + "/arm_driver", "executes rig " + r + "'s BucketCommand, reports BucketState",
                     {{part, {"BucketState", "ArmSetpoint"}, {"BucketCommand", "ArmFeedback"}}}});
    roles.push_back({r + "/mocap_bridge", "publishes rig " + r + "'s RockPose", {{part, {"RockPose"}, {}}}});
    roles.push_back({r + "/estimator", "estimates rig " + r + "'s rock (RockEstimate); asks the model server",
                     {{part, {"RockEstimate"}, {"RockPose", "BucketState", "BucketCommand", "EpisodeEvent"}}, ModelClient()}});
    roles.push_back({r + "/optimizer", "the only controller of rig " + r + ": BucketCommand, ControllerState; asks the model server",
                     {{part, {"BucketCommand", "ControllerState"}, {"RockEstimate", "BucketState", "EpisodeEvent"}},
                      ModelClient()}});
    roles.push_back({r + "/recorder", "reads every topic of rig " + r + ", writes nothing", {{part, {}, {"*"}}}});
  }
  roles.push_back({"compute/model_server", "answers Predict and ModelReload for every rig, publishes ModelStatus",
                   {{{"model"}, {"rr/Predict", "rr/ModelReload", "ModelStatus"}, {"rq/Predict", "rq/ModelReload"}}}});
  roles.push_back({"operator",
                   "resets the simulators, marks episodes, swaps models; reads all; never commands an arm",
                   {{all_rigs, {"rq/SimReset", "EpisodeEvent"}, {"*"}},
                    {{"model"}, {"rq/ModelReload", "rq/Predict"}, {"*"}}}});
  roles.push_back({"collector",
                   "rockex collect: moves every rig's arm (BucketCommand), resets the simulators, marks episodes; reads the rigs",
                   {{all_rigs, {"BucketCommand", "rq/SimReset", "EpisodeEvent"}, {"*"}}}});
  roles.push_back({"observer", "reads every topic of every rig and of the model server, writes nothing",
                   {{everything, {}, {"*"}}}});
  roles.push_back({"bench", "the benchmarks: Echo rpc in partition bench, a Predict client",
                   {{{"bench"}, {"rq/Echo", "rr/Echo"}, {"rq/Echo", "rr/Echo"}}, ModelClient()}});
  return roles;
}

DomainRange ParseDomains(const std::string& text) {
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    // Cyclone's access control accepts domain ids 0..230 only (not 231-232).
    if (used != s.size() || s.empty() || v < 0 || v > 230) {
      throw std::invalid_argument("domain '" + text + "' is not a domain id 0..230 (DDS Security) or a range like 5-9");
    }
    return v;
  };
  const auto dash = text.find('-');
  DomainRange d;
  d.min = number(text.substr(0, dash));
  d.max = dash == std::string::npos ? d.min : number(text.substr(dash + 1));
  if (d.max < d.min) throw std::invalid_argument("domain range '" + text + "' is empty");
  return d;
}

Protection ParseProtection(const std::string& text) {
  if (text == "encrypt") return Protection::kEncrypt;
  if (text == "sign") return Protection::kSign;
  throw std::invalid_argument("protection '" + text + "' is neither 'encrypt' nor 'sign'");
}

const char* ToString(Protection p) { return p == Protection::kSign ? "SIGN" : "ENCRYPT"; }

std::string GovernanceXml(const DomainRange& domains, Protection protection) {
  const std::string kind = ToString(protection);
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- rockex DDS Security governance (rockex security init) -->\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n" +
         DomainsXml(domains, "      ") +
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>" + kind + "</metadata_protection_kind>\n"
         "          <data_protection_kind>" + kind + "</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string PermissionsXml(const Role& role, const std::string& subject, const DomainRange& domains,
                           const std::string& not_before, const std::string& not_after) {
  std::string x =
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<!-- rockex DDS Security permissions of " + Escape(role.identity) + ": " + Escape(role.summary) + " -->\n"
      "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
      "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
      "  <permissions>\n"
      "    <grant name=\"" + Escape(role.identity) + "\">\n"
      "      <subject_name>" + Escape(subject) + "</subject_name>\n"
      "      <validity><not_before>" + not_before + "</not_before><not_after>" + not_after + "</not_after></validity>\n"
      "      <allow_rule>\n" + DomainsXml(domains, "        ");
  for (const auto& g : role.grants) {
    if (!g.publish.empty()) x += Criteria("publish", g.publish, g.partitions);
    if (!g.subscribe.empty()) x += Criteria("subscribe", g.subscribe, g.partitions);
  }
  x += "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return x;
}

bool Allows(const Role& role, const std::string& topic, const std::string& partition, bool publish) {
  for (const auto& g : role.grants) {
    bool in_partition = false;
    for (const auto& p : g.partitions) in_partition = in_partition || p == partition;
    if (!in_partition) continue;
    for (const auto& t : publish ? g.publish : g.subscribe) {
      if (Matches(t, topic)) return true;
    }
  }
  return false;
}

}  // namespace rockex::security
