// Reference check: an MCAP file of real rockex samples (CDR bytes from
// Cyclone DDS's own serializer, IDL text as the omgidl schema), written by
// McapWriter, must decode field for field with the npm reference libraries
// (@mcap/core indexed + streaming readers, @foxglove/omgidl-serialization)
// through tests/js/mcap_decode.mjs; so must a recovered truncated file.
// Skips only when `node` is not installed.
#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <sys/wait.h>

#include <array>
#include <cmath>
#include <map>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "estimation.h"
#include "idl/idl_text.h"
#include "model.h"
#include "recording/mcap_reader.h"
#include "recording/mcap_recover.h"
#include "recording/mcap_writer.h"
#include "rig.h"
#include "unit/recording/test_files.h"

namespace rockex::recording {
namespace {

using json = nlohmann::json;

std::string FindNode() {
  const char* path = std::getenv("PATH");
  std::string p = path ? path : "";
  size_t start = 0;
  while (start <= p.size()) {
    size_t end = p.find(':', start);
    if (end == std::string::npos) end = p.size();
    std::string candidate = p.substr(start, end - start) + "/node";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
    start = end + 1;
  }
  return {};
}

std::string SourceDir() {
  const char* s = std::getenv("ROCKEX_SOURCE");
  return s ? s : ROCKEX_TEST_SOURCE_DIR;
}

// Runs `cmd`, returns its stdout and exit status.
std::pair<std::string, int> RunCommand(const std::string& cmd) {
  std::string out;
  FILE* f = ::popen(cmd.c_str(), "r");
  if (f == nullptr) return {"", -1};
  std::array<char, 65536> buf{};
  size_t n;
  while ((n = std::fread(buf.data(), 1, buf.size(), f)) > 0) out.append(buf.data(), n);
  int status = ::pclose(f);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

// Serializes samples the way a DataWriter does: write on a local writer and
// take the serialized sample (dds_takecdr) from a local reader.
class CdrSource {
 public:
  CdrSource() {
    participant_ = dds_create_participant(DDS_DOMAIN_DEFAULT, nullptr, nullptr);
    if (participant_ < 0) throw std::runtime_error(std::string("participant: ") + dds_strretcode(participant_));
    dds_qos_t* pq = dds_create_qos();
    const std::string partition = "mcap_npm_test/" + std::to_string(::getpid());
    dds_qset_partition1(pq, partition.c_str());
    publisher_ = dds_create_publisher(participant_, pq, nullptr);
    subscriber_ = dds_create_subscriber(participant_, pq, nullptr);
    dds_delete_qos(pq);
    if (publisher_ < 0 || subscriber_ < 0) throw std::runtime_error("publisher/subscriber");
  }
  ~CdrSource() { dds_delete(participant_); }

  template <typename T>
  std::vector<uint8_t> Serialize(const dds_topic_descriptor_t* desc, const char* topic_name, const T& sample) {
    auto& e = endpoints_[topic_name];
    if (e.writer == 0) {
      dds_entity_t topic = dds_create_topic(participant_, desc, topic_name, nullptr, nullptr);
      if (topic < 0) throw std::runtime_error(std::string("topic: ") + dds_strretcode(topic));
      dds_qos_t* q = dds_create_qos();
      dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
      dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
      e.writer = dds_create_writer(publisher_, topic, q, nullptr);
      e.reader = dds_create_reader(subscriber_, topic, q, nullptr);
      dds_delete_qos(q);
      if (e.writer < 0 || e.reader < 0) throw std::runtime_error("writer/reader");
    }
    dds_return_t rc = dds_write(e.writer, &sample);
    if (rc < 0) throw std::runtime_error(std::string("write: ") + dds_strretcode(rc));
    for (int attempt = 0; attempt < 5000; ++attempt) {
      struct ddsi_serdata* sd = nullptr;
      dds_sample_info_t info;
      dds_return_t n = dds_takecdr(e.reader, &sd, 1, &info, DDS_ANY_STATE);
      if (n < 0) throw std::runtime_error(std::string("takecdr: ") + dds_strretcode(n));
      if (n == 1) {
        std::vector<uint8_t> bytes(ddsi_serdata_size(sd));
        ddsi_serdata_to_ser(sd, 0, bytes.size(), bytes.data());
        ddsi_serdata_unref(sd);
        return bytes;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    throw std::runtime_error("sample not delivered locally");
  }

 private:
  struct Endpoints {
    dds_entity_t writer = 0;
    dds_entity_t reader = 0;
  };
  dds_entity_t participant_ = 0;
  dds_entity_t publisher_ = 0;
  dds_entity_t subscriber_ = 0;
  std::map<std::string, Endpoints> endpoints_;
};

struct Expected {
  std::string topic;
  uint64_t log_time_ns;
  uint64_t publish_time_ns;
  uint32_t sequence;
  json fields;
};

std::string U64(uint64_t v) { return std::to_string(v); }
std::string I64(int64_t v) { return std::to_string(v); }

class McapNpmReference : public ::testing::Test {
 protected:
  void SetUp() override {
    node_ = FindNode();
    if (node_.empty()) GTEST_SKIP() << "node is not installed: the npm MCAP reference check cannot run";
    script_ = SourceDir() + "/tests/js/mcap_decode.mjs";
    ASSERT_TRUE(std::filesystem::exists(SourceDir() + "/tests/js/node_modules/@mcap/core"))
        << "tests/js/node_modules missing: run `npm ci` in tests/js (deploy/setup.sh does)";
  }

  // Writes n_each samples of each type; returns what the decoder must print.
  std::vector<Expected> WriteRecording(const std::string& path, int n_each, McapWriterOptions options) {
    CdrSource cdr;
    McapWriter w(path, options);
    auto schema = [&](const char* name, const char* file) {
      return w.AddSchema({0, name, "omgidl", std::string(idl::IdlFileText(file))});
    };
    auto channel = [&](uint16_t schema_id, const char* topic, const char* type) {
      return w.AddChannel({0, schema_id, topic, "cdr",
                           {{"partition", "rig/rig1"}, {"type", type}, {"qos", "reliable,keep_last(8),volatile"}}});
    };
    const uint16_t c_pose = channel(schema("rockex::RockPose", "rig"), "RockPose", "rockex::RockPose");
    const uint16_t c_bucket = channel(schema("rockex::BucketState", "rig"), "BucketState", "rockex::BucketState");
    const uint16_t c_reply = channel(schema("rockex::PredictReply", "model"), "PredictReply", "rockex::PredictReply");
    const uint16_t c_est = channel(schema("rockex::RockEstimate", "estimation"), "RockEstimate", "rockex::RockEstimate");

    std::vector<Expected> expected;
    uint32_t seq = 0;
    auto put = [&](uint16_t ch, const char* topic, const std::vector<uint8_t>& bytes, json fields) {
      ++seq;
      const uint64_t t = 5'000'000'000ull + seq * 1'000'000ull;
      w.Write(ch, seq, t, t - 250, bytes);
      expected.push_back({topic, t, t - 250, seq, std::move(fields)});
    };
    for (int k = 0; k < n_each; ++k) {
      rockex_RockPose pose{};
      pose.body_id = 3 + k;
      pose.stamp_ns = -1'234'567'890'123ll + k;  // negative: int64 sign survives
      pose.frame_number = 18'000'000'000'000'000'000ull + static_cast<uint64_t>(k);  // > 2^63
      pose.x_m = 0.1 * k + 1.0 / 3.0;
      pose.z_m = -0.25 - k;
      pose.theta_rad = 1e-300 * (k + 1);
      pose.mean_error_m = 0.000123;
      pose.tracking_valid = (k % 2) == 0;
      put(c_pose, "RockPose", cdr.Serialize(&rockex_RockPose_desc, "RockPose", pose),
          {{"body_id", pose.body_id}, {"stamp_ns", I64(pose.stamp_ns)}, {"frame_number", U64(pose.frame_number)},
           {"x_m", pose.x_m}, {"z_m", pose.z_m}, {"theta_rad", pose.theta_rad},
           {"mean_error_m", pose.mean_error_m}, {"tracking_valid", pose.tracking_valid}});

      rockex_BucketState bs{};
      bs.stamp_ns = 42 + k;
      bs.x_m = 1.5;
      bs.z_m = -0.5 * k;
      bs.theta_rad = 0.7;
      bs.vx_mps = 0.01;
      bs.vz_mps = -0.02;
      bs.omega_radps = 0.003 * k;
      bs.mode = static_cast<rockex_BucketMode>(k % 5);
      bs.active_command_id = 7u + static_cast<uint64_t>(k);
      bs.last_completed_command_id = 6u;
      bs.last_rejected_command_id = 0u;
      std::string reason = k == 0 ? "" : "stale command " + std::to_string(k) + std::string(k % 3 == 0 ? 100 : 0, 'x');
      std::snprintf(bs.reason, sizeof bs.reason, "%s", reason.c_str());
      put(c_bucket, "BucketState", cdr.Serialize(&rockex_BucketState_desc, "BucketState", bs),
          {{"stamp_ns", I64(bs.stamp_ns)}, {"x_m", bs.x_m}, {"z_m", bs.z_m}, {"theta_rad", bs.theta_rad},
           {"vx_mps", bs.vx_mps}, {"vz_mps", bs.vz_mps}, {"omega_radps", bs.omega_radps},
           {"mode", static_cast<int>(bs.mode)}, {"active_command_id", U64(bs.active_command_id)},
           {"last_completed_command_id", U64(bs.last_completed_command_id)},
           {"last_rejected_command_id", U64(bs.last_rejected_command_id)}, {"reason", std::string(bs.reason)}});

      rockex_PredictReply rep{};
      rep.client_id = 0xABCDEF0123456789ull;
      rep.seq = static_cast<uint64_t>(k);
      std::snprintf(rep.server_id, sizeof rep.server_id, "model-server-%d", k);
      rep.status = k % 2 == 0 ? 0 : -3;
      std::snprintf(rep.error, sizeof rep.error, "%s", k % 2 == 0 ? "" : "bad input");
      std::snprintf(rep.model_id, sizeof rep.model_id, "sha256:%08x", 0xdeadbeefu + static_cast<unsigned>(k));
      rep.model_version = 2;
      rep.n_points = static_cast<uint32_t>(k % 4);
      std::vector<double> mean(3 * rep.n_points);
      std::vector<double> var(3 * rep.n_points);
      std::vector<double> grad(k % 4 == 3 ? 24 * rep.n_points : 0);
      for (size_t i = 0; i < mean.size(); ++i) {
        mean[i] = 0.001 * static_cast<double>(i) - 0.5;
        var[i] = 1e-6 * static_cast<double>(i + 1);
      }
      for (size_t i = 0; i < grad.size(); ++i) grad[i] = std::sin(static_cast<double>(i));
      rep.mean = {static_cast<uint32_t>(mean.size()), static_cast<uint32_t>(mean.size()), mean.data(), false};
      rep.variance = {static_cast<uint32_t>(var.size()), static_cast<uint32_t>(var.size()), var.data(), false};
      rep.mean_gradient = {static_cast<uint32_t>(grad.size()), static_cast<uint32_t>(grad.size()), grad.data(), false};
      rep.variance_gradient = {0, 0, nullptr, false};
      put(c_reply, "PredictReply", cdr.Serialize(&rockex_PredictReply_desc, "PredictReply", rep),
          {{"client_id", U64(rep.client_id)}, {"seq", U64(rep.seq)}, {"server_id", std::string(rep.server_id)},
           {"status", rep.status}, {"error", std::string(rep.error)}, {"model_id", std::string(rep.model_id)},
           {"model_version", rep.model_version}, {"n_points", rep.n_points}, {"mean", mean}, {"variance", var},
           {"mean_gradient", grad}, {"variance_gradient", json::array()}});

      rockex_RockEstimate est{};
      est.stamp_ns = 1000 * k;
      est.step = static_cast<uint64_t>(k);
      est.command_id = 100u + static_cast<uint64_t>(k);
      std::vector<double> m5(5);
      std::vector<double> c25(25);
      std::vector<double> in3(3);
      for (int i = 0; i < 5; ++i) m5[i] = est.mean[i] = 0.1 * i + k;
      for (int i = 0; i < 25; ++i) c25[i] = est.covariance[i] = (i % 6 == 0) ? 0.01 * (k + 1) : 1e-5 * i;
      for (int i = 0; i < 3; ++i) in3[i] = est.innovation[i] = -0.001 * i;
      est.nis = 2.5 + k;
      est.updated = k % 3 != 0;
      est.stale = false;
      std::snprintf(est.model_server_id, sizeof est.model_server_id, "ms-a");
      est.model_version = 9;
      std::snprintf(est.reason, sizeof est.reason, "%s", k % 3 == 0 ? "tracking lost" : "");
      est.note = k % 3 == 0 ? rockex_ESTIMATE_NO_POSE : rockex_ESTIMATE_UPDATED;
      est.command_seen = k % 2 == 0;
      put(c_est, "RockEstimate", cdr.Serialize(&rockex_RockEstimate_desc, "RockEstimate", est),
          {{"stamp_ns", I64(est.stamp_ns)}, {"step", U64(est.step)}, {"command_id", U64(est.command_id)},
           {"mean", m5}, {"covariance", c25}, {"innovation", in3}, {"nis", est.nis}, {"updated", est.updated},
           {"stale", est.stale}, {"model_server_id", std::string(est.model_server_id)},
           {"model_version", est.model_version}, {"reason", std::string(est.reason)},
           {"note", static_cast<int>(est.note)}, {"command_seen", static_cast<bool>(est.command_seen)}});
    }
    w.Flush();
    size_at_last_flush_ = w.size_bytes();
    w.Close();
    return expected;
  }

  // Decodes `path` with the npm libraries and checks every field of every message.
  void ExpectDecodesTo(const std::string& path, const std::vector<Expected>& expected) {
    auto [out, status] = RunCommand(node_ + " " + script_ + " " + path);
    ASSERT_EQ(status, 0) << "mcap_decode.mjs failed on " << path;
    std::vector<json> lines;
    size_t start = 0;
    while (start < out.size()) {
      size_t end = out.find('\n', start);
      if (end == std::string::npos) end = out.size();
      if (end > start) lines.push_back(json::parse(out.substr(start, end - start)));
      start = end + 1;
    }
    ASSERT_EQ(lines.size(), expected.size());
    for (size_t i = 0; i < lines.size(); ++i) {
      const json& got = lines[i];
      const Expected& want = expected[i];
      EXPECT_EQ(got.at("topic"), want.topic) << i;
      EXPECT_EQ(got.at("log_time"), U64(want.log_time_ns)) << i;
      EXPECT_EQ(got.at("publish_time"), U64(want.publish_time_ns)) << i;
      EXPECT_EQ(got.at("sequence"), want.sequence) << i;
      EXPECT_EQ(got.at("schema"), "rockex::" + want.topic) << i;
      const json& f = got.at("fields");
      EXPECT_EQ(f.size(), want.fields.size()) << i << " " << f.dump();
      for (const auto& [key, value] : want.fields.items()) {
        ASSERT_TRUE(f.contains(key)) << want.topic << " lacks " << key << ": " << f.dump();
        EXPECT_EQ(f.at(key), value) << want.topic << "." << key << " message " << i;  // exact, doubles too
      }
    }
  }

  std::string node_;
  std::string script_;
  uint64_t size_at_last_flush_ = 0;
};

TEST_F(McapNpmReference, RealTypesDecodeFieldForField) {
  testing::ScratchDir dir;
  McapWriterOptions o;
  o.chunk_size_bytes = 4096;  // several chunks
  const auto expected = WriteRecording(dir.File("rec.mcap"), 25, o);
  ASSERT_EQ(expected.size(), 100u);
  McapReader reader(dir.File("rec.mcap"));
  ASSERT_GT(reader.chunk_indexes().size(), 2u);
  ExpectDecodesTo(dir.File("rec.mcap"), expected);
}

TEST_F(McapNpmReference, RecoveredTruncatedFileDecodes) {
  testing::ScratchDir dir;
  McapWriterOptions o;
  o.chunk_size_bytes = 3000;
  const auto expected = WriteRecording(dir.File("rec.mcap"), 25, o);
  // Cut inside the data section, part way into a chunk.
  auto bytes = testing::ReadBytes(dir.File("rec.mcap"));
  std::vector<uint64_t> ends;
  McapReader reader(dir.File("rec.mcap"));
  reader.ForEachMessage({}, [&](const MessageView& m) { ends.push_back(m.file_offset + m.record_size); });
  ASSERT_EQ(ends.size(), expected.size());
  const uint64_t cut = ends[62] + 17;  // message 62 complete, 63 cut
  ASSERT_LT(cut, ends[63]);
  testing::WriteBytes(dir.File("cut.mcap"), bytes, cut);
  RecoveryReport rep = Recover(dir.File("cut.mcap"), dir.File("recovered.mcap"));
  ASSERT_EQ(rep.messages, 63u);
  ExpectDecodesTo(dir.File("recovered.mcap"),
                  std::vector<Expected>(expected.begin(), expected.begin() + 63));
}

}  // namespace
}  // namespace rockex::recording
