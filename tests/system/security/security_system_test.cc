// DDS Security end to end (issue 20), every participant a real process with
// Cyclone's real plugins, the PKI made by `rockex security init` for the
// leased test domain:
// - the PKI's documents verify with the openssl command (an independent
//   S/MIME implementation), its private keys are 0600;
// - next to a secure arm driver, a plain participant sees none of the rig's
//   topics and its BucketCommand never reaches the arm; a valid identity of
//   another rig cannot create rig1's BucketCommand writer; an expired
//   certificate and a permissions document edited after signing are refused
//   with one line naming the file; the operator identity cannot create a
//   BucketCommand writer; the arm stays where it was; and rig1's own
//   optimizer identity, and the collector's, do move it (so the test could
//   fail);
// - a revoked certificate (`rockex security revoke`) no longer reaches the
//   arm of a host that has the new list, even from a host that still holds
//   the old one, while an identity not revoked still does;
// - the recorder's identity records a stream completely, and neither it nor
//   the observer may create a single writer;
// - a secure rig, every service its own identity, runs a campaign trial to
//   a verdict.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>

#include "dds/raw.h"
#include "dds/types.h"
#include "process.h"
#include "recording/mcap_reader.h"
#include "rig/dataset.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Process;

struct Result {
  int rc = -1;
  std::string out, err;
};

// Runs argv with extra environment to its end; stdout and stderr.
Result Exec(const std::vector<std::string>& argv, const std::vector<std::string>& env = {},
           std::chrono::seconds timeout = 60s) {
  static int n = 0;
  const fs::path err = fs::temp_directory_path() / ("security_test_err_" + std::to_string(::getpid()) + "_" +
                                                    std::to_string(n++));
  Result r;
  {
    Process p(argv, env, err.string());
    r.out = test::JoinLines(p.ReadAll(std::chrono::duration_cast<std::chrono::milliseconds>(timeout)));
    const auto rc = p.Wait(30s);
    r.rc = rc ? *rc : -1;
  }
  r.err = test::ReadFile(err.string());
  fs::remove(err);
  return r;
}

std::string Describe(const Result& r) { return "rc " + std::to_string(r.rc) + "\nstdout:\n" + r.out + "stderr:\n" + r.err; }

class SecuritySystem : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("security_system_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    domain_ = std::to_string(test::TestDomain());
    rig_ = "sec" + std::to_string(::getpid());
    other_ = rig_ + "b";
    pki_ = dir_ / "pki";
    const Result init = Exec({test::BinPath("rockex"), "security", "init", "--out", pki_.string(), "--rigs",
                             rig_ + "," + other_, "--domain", domain_});
    ASSERT_EQ(init.rc, 0) << Describe(init);
    // A copy whose optimizer certificate expired yesterday (same CAs).
    fs::copy(pki_, dir_ / "expired", fs::copy_options::recursive);
    const Result rot = Exec({test::BinPath("rockex"), "security", "rotate", "--out", (dir_ / "expired").string(),
                            "--identity", rig_ + "/optimizer", "--days", "1", "--valid-from-days", "-2"});
    ASSERT_EQ(rot.rc, 0) << Describe(rot);
    // A copy whose optimizer permissions were edited after signing: it
    // grants itself ArmSetpoint (the text stays in the S/MIME clear part).
    fs::copy(pki_, dir_ / "edited", fs::copy_options::recursive);
    const fs::path p7s = dir_ / "edited" / "identities" / (rig_ + ".optimizer") / "permissions.p7s";
    std::string text = test::ReadFile(p7s.string());
    const auto at = text.find("<topic>ControllerState</topic>");
    ASSERT_NE(at, std::string::npos);
    text.replace(at, std::string("<topic>ControllerState</topic>").size(), "<topic>ArmSetpoint</topic>    ");
    std::ofstream(p7s) << text;
  }
  static void TearDownTestSuite() {
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_);
  }

  // A rockex binary's argv with the common flags of this test.
  static std::vector<std::string> Bin(const std::string& name, std::vector<std::string> args,
                                      const fs::path& pki = {}) {
    std::vector<std::string> argv{name.find('/') == std::string::npos ? test::BinPath(name) : name, "--domain",
                                  domain_, "--rig", rig_, "--log-level", "warn"};
    if (!pki.empty()) {
      argv.push_back("--security");
      argv.push_back(pki.string());
    }
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  static std::string Peer() { return test::TestBinPath("security_peer"); }
  static std::string As(const std::string& identity) { return "ROCKEX_IDENTITY=" + identity; }

  static fs::path dir_, pki_;
  static std::string domain_, rig_, other_;
};
fs::path SecuritySystem::dir_, SecuritySystem::pki_;
std::string SecuritySystem::domain_, SecuritySystem::rig_, SecuritySystem::other_;

TEST_F(SecuritySystem, PkiVerifiesWithOpensslAndKeysArePrivate) {
  const Result gov = Exec({"/usr/bin/openssl", "smime", "-verify", "-text", "-in", (pki_ / "governance.p7s").string(),
                          "-CAfile", (pki_ / "permissions_ca.pem").string(), "-out", "/dev/null"});
  EXPECT_EQ(gov.rc, 0) << Describe(gov);
  const fs::path id = pki_ / "identities" / (rig_ + ".optimizer");
  const Result perm = Exec({"/usr/bin/openssl", "smime", "-verify", "-text", "-in", (id / "permissions.p7s").string(),
                           "-CAfile", (pki_ / "permissions_ca.pem").string()});
  EXPECT_EQ(perm.rc, 0) << Describe(perm);
  const Result subject = Exec({"/usr/bin/openssl", "x509", "-noout", "-subject", "-nameopt", "RFC2253", "-in",
                              (id / "identity.pem").string()});
  ASSERT_EQ(subject.rc, 0) << Describe(subject);
  // The permissions name exactly the certificate's subject (no spaces after commas).
  const std::string name = subject.out.substr(subject.out.find('=') + 1, subject.out.find('\n') - subject.out.find('=') - 1);
  EXPECT_NE(perm.out.find("<subject_name>" + name + "</subject_name>"), std::string::npos) << name << "\n" << perm.out;
  EXPECT_NE(perm.out.find("<partition>rig/" + rig_ + "</partition>"), std::string::npos) << perm.out;
  for (const fs::path& key : {id / "identity.key", pki_ / "ca" / "identity_ca.key", pki_ / "ca" / "permissions_ca.key"}) {
    struct stat st {};
    ASSERT_EQ(::stat(key.c_str(), &st), 0) << key;
    EXPECT_EQ(st.st_mode & 0777, 0600u) << key;
  }
  // `rockex security check` agrees with Cyclone's view below: every identity ok.
  const Result check = Exec(Bin("rockex", {"security", "check", "--out", pki_.string()}));
  EXPECT_EQ(check.rc, 0) << Describe(check);
}

TEST_F(SecuritySystem, IntrudersCannotMoveTheArm) {
  Process arm(Bin("rockex-arm_driver", {"--backend", "loopback", "--idle-state-period-s", "0.2"}, pki_), {},
              (dir_ / "arm_driver.err").string());
  ASSERT_TRUE(arm.WaitFor("ready", 30s)) << test::ReadFile((dir_ / "arm_driver.err").string());
  const Result before = Exec(Bin(Peer(), {"state"}, pki_), {As("observer")});
  ASSERT_EQ(before.rc, 0) << Describe(before);

  // A plain participant sees no rig topic; the observer identity sees them.
  const Result plain_topics = Exec(Bin("rockex", {"topics", "--json", "--wait", "2"}));
  ASSERT_EQ(plain_topics.rc, 0) << Describe(plain_topics);
  EXPECT_EQ(plain_topics.out.find("rig/" + rig_), std::string::npos) << plain_topics.out;
  // (The observer must also finish the authentication handshake: more time
  // than the plain one's 2 s on a loaded machine.)
  const Result secure_topics = Exec(Bin("rockex", {"topics", "--json", "--wait", "10"}, pki_));
  ASSERT_EQ(secure_topics.rc, 0) << Describe(secure_topics);
  EXPECT_NE(secure_topics.out.find("rig/" + rig_), std::string::npos) << secure_topics.out;

  // A plain participant's BucketCommand writer never matches the arm's reader.
  const Result plain = Exec(Bin(Peer(), {"command", "--match-timeout-s", "3"}));
  EXPECT_EQ(plain.rc, 0) << Describe(plain);
  EXPECT_NE(plain.out.find("matched 0"), std::string::npos) << Describe(plain);

  // The other rig's optimizer: a valid identity, but not rig/<rig_>'s.
  const Result wrong_rig = Exec(Bin(Peer(), {"command"}, pki_), {As(other_ + "/optimizer")});
  EXPECT_EQ(wrong_rig.rc, 2) << Describe(wrong_rig);
  EXPECT_NE(wrong_rig.err.find("BucketCommand in partition 'rig/" + rig_ + "'"), std::string::npos) << wrong_rig.err;
  EXPECT_NE(wrong_rig.err.find(other_ + ".optimizer/permissions.xml"), std::string::npos) << wrong_rig.err;

  // The operator identity (campaigns, the console) may not command an arm.
  const Result op = Exec(Bin(Peer(), {"command"}, pki_), {As("operator")});
  EXPECT_EQ(op.rc, 2) << Describe(op);
  EXPECT_NE(op.err.find("BucketCommand in partition 'rig/" + rig_ + "': not allowed by DDS Security"),
            std::string::npos)
      << op.err;

  // An expired certificate: one line naming the file and the fix.
  const Result expired = Exec(Bin(Peer(), {"command"}, dir_ / "expired"), {As(rig_ + "/optimizer")});
  EXPECT_EQ(expired.rc, 2) << Describe(expired);
  EXPECT_NE(expired.err.find(rig_ + ".optimizer/identity.pem expired on"), std::string::npos) << expired.err;
  EXPECT_NE(expired.err.find("fix: `rockex security rotate"), std::string::npos) << expired.err;
  EXPECT_EQ(std::count(expired.err.begin(), expired.err.end(), '\n'), 1) << expired.err;

  // Permissions edited after signing.
  const Result edited = Exec(Bin(Peer(), {"command"}, dir_ / "edited"), {As(rig_ + "/optimizer")});
  EXPECT_EQ(edited.rc, 2) << Describe(edited);
  EXPECT_NE(edited.err.find(rig_ + ".optimizer/permissions.p7s does not verify"), std::string::npos) << edited.err;
  EXPECT_NE(edited.err.find("edited after signing"), std::string::npos) << edited.err;

  // The arm has not moved and completed nothing.
  const Result after = Exec(Bin(Peer(), {"state"}, pki_), {As("observer")});
  ASSERT_EQ(after.rc, 0) << Describe(after);
  EXPECT_EQ(after.out, before.out);

  // The rig's own optimizer identity does move it: the checks above could fail.
  const Result own = Exec(Bin(Peer(), {"command", "--dx", "0.03"}, pki_), {As(rig_ + "/optimizer")});
  EXPECT_EQ(own.rc, 0) << Describe(own);
  EXPECT_NE(own.out.find("matched 1"), std::string::npos) << Describe(own);
  EXPECT_NE(own.out.find("completed 900001"), std::string::npos) << Describe(own);
  const Result moved = Exec(Bin(Peer(), {"state"}, pki_), {As("observer")});
  ASSERT_EQ(moved.rc, 0) << Describe(moved);
  double x0 = 0, x1 = 0;
  ASSERT_EQ(std::sscanf(before.out.c_str(), "state %lf", &x0), 1) << before.out;
  ASSERT_EQ(std::sscanf(moved.out.c_str(), "state %lf", &x1), 1) << moved.out;
  EXPECT_NEAR(x1 - x0, 0.03, 1e-3) << before.out << moved.out;
  // So does `rockex collect`'s identity.
  const Result collector = Exec(Bin(Peer(), {"command", "--dx", "0.02", "--command-id", "900002"}, pki_),
                                {As("collector")});
  EXPECT_EQ(collector.rc, 0) << Describe(collector);
  EXPECT_NE(collector.out.find("completed 900002"), std::string::npos) << Describe(collector);
  arm.Signal(SIGINT);
  EXPECT_EQ(arm.Wait(15s), 0);
}

TEST_F(SecuritySystem, ARevokedIdentityNoLongerReachesTheArm) {
  // The PKI host revokes rig_/optimizer (a stolen laptop) and the arm's host
  // gets the new list; the laptop still holds the old PKI copy, whose list
  // says nothing about it, so only the arm driver's side can refuse it.
  const fs::path revoked = dir_ / "revoked";
  fs::copy(pki_, revoked, fs::copy_options::recursive);
  const Result rev = Exec({test::BinPath("rockex"), "security", "revoke", "--out", revoked.string(), "--identity",
                           rig_ + "/optimizer"});
  ASSERT_EQ(rev.rc, 0) << Describe(rev);
  Process arm(Bin("rockex-arm_driver", {"--backend", "loopback", "--idle-state-period-s", "0.2"}, revoked), {},
              (dir_ / "arm_driver_revoked.err").string());
  ASSERT_TRUE(arm.WaitFor("ready", 30s)) << test::ReadFile((dir_ / "arm_driver_revoked.err").string());
  const Result before = Exec(Bin(Peer(), {"state"}, revoked), {As("observer")});
  ASSERT_EQ(before.rc, 0) << Describe(before);

  // The revoked certificate from the old copy: the handshake fails, its
  // writer never matches the arm's reader.
  const Result stolen = Exec(Bin(Peer(), {"command", "--dx", "0.03", "--match-timeout-s", "6"}, pki_),
                             {As(rig_ + "/optimizer")});
  EXPECT_EQ(stolen.rc, 0) << Describe(stolen);
  EXPECT_NE(stolen.out.find("matched 0"), std::string::npos) << Describe(stolen);
  // With the new list on its own host, it is refused before it starts.
  const Result local = Exec(Bin(Peer(), {"command"}, revoked), {As(rig_ + "/optimizer")});
  EXPECT_EQ(local.rc, 2) << Describe(local);
  EXPECT_NE(local.err.find(rig_ + ".optimizer/identity.pem was revoked on"), std::string::npos) << local.err;
  const Result after = Exec(Bin(Peer(), {"state"}, revoked), {As("observer")});
  ASSERT_EQ(after.rc, 0) << Describe(after);
  EXPECT_EQ(after.out, before.out);

  // An identity that is not revoked, from the same old copy, still moves it
  // (so the refusal above is the list's doing, and the test could fail).
  const Result collector = Exec(Bin(Peer(), {"command", "--dx", "0.02", "--command-id", "900003"}, pki_),
                                {As("collector")});
  EXPECT_EQ(collector.rc, 0) << Describe(collector);
  EXPECT_NE(collector.out.find("completed 900003"), std::string::npos) << Describe(collector);
  arm.Signal(SIGINT);
  EXPECT_EQ(arm.Wait(15s), 0);
}

TEST_F(SecuritySystem, RecorderRecordsEverythingAndReadOnlyIdentitiesPublishNothing) {
  for (const std::string& who : {rig_ + "/recorder", std::string("observer")}) {
    const Result any = Exec(Bin(Peer(), {"publish-any"}, pki_), {As(who)});
    ASSERT_EQ(any.rc, 0) << Describe(any);
    EXPECT_EQ(any.out.find("allowed"), std::string::npos) << who << ":\n" << any.out;
    EXPECT_EQ(std::count(any.out.begin(), any.out.end(), '\n'), 16) << any.out;
  }
  const fs::path rec = dir_ / "recordings";
  Process recorder(Bin("rockex-recorder", {"--out", rec.string()}, pki_), {}, (dir_ / "recorder.err").string());
  ASSERT_TRUE(recorder.WaitFor("recording", 30s)) << test::ReadFile((dir_ / "recorder.err").string());
  const Result poses = Exec(Bin(Peer(), {"poses", "--count", "500"}, pki_), {As(rig_ + "/mocap_bridge")});
  ASSERT_EQ(poses.rc, 0) << Describe(poses);
  ASSERT_NE(poses.out.find("acked 500"), std::string::npos) << Describe(poses);
  recorder.Signal(SIGINT);
  ASSERT_EQ(recorder.Wait(20s), 0) << test::ReadFile((dir_ / "recorder.err").string());
  std::vector<uint64_t> frames;
  for (const auto& e : fs::directory_iterator(rec)) {
    if (e.path().extension() != ".mcap") continue;
    recording::McapReader reader(e.path().string());
    const recording::Channel* ch = reader.FindChannel("/" + rig_ + "/RockPose");
    if (ch == nullptr) continue;
    recording::ReadOptions ro;
    ro.topics = {ch->topic};
    reader.ForEachMessage(ro, [&](const recording::MessageView& m) {
      dds::Owned<rockex_RockPose> p;
      std::string why;
      ASSERT_TRUE(dds::DecodeCdr(m.data, p, &why)) << why;
      frames.push_back(p->frame_number);
    });
  }
  ASSERT_EQ(frames.size(), 500u);
  for (std::size_t i = 0; i < frames.size(); ++i) ASSERT_EQ(frames[i], i + 1);
}

// 40 rows of smooth synthetic rock motion: a model the server loads quickly.
void WriteTinyDataset(const fs::path& path) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-1, 1);
  std::ofstream f(path);
  f << rig::DatasetHeader(false) << "\n";
  f.precision(17);
  for (int i = 0; i < 40; ++i) {
    const double xi[8] = {0.1 * u(rng), 0.05 * u(rng), 0.3 * u(rng), 0.2 * u(rng), 0.1 + 0.05 * u(rng),
                          1.5 * u(rng), 0.01 + 0.01 * u(rng), 0.05 * u(rng)};
    for (double v : xi) f << v << ",";
    f << 0.5 * xi[6] * std::cos(xi[5]) << "," << 0.3 * xi[6] * std::sin(xi[5]) << "," << 0.2 * xi[7] << "\n";
  }
}

TEST_F(SecuritySystem, SecureRigRunsACampaignTrialToAVerdict) {
  WriteTinyDataset(dir_ / "d.csv");
  const Result train = Exec({test::BinPath("rockex"), "train", "--data", (dir_ / "d.csv").string(), "--out",
                            (dir_ / "m.pb").string(), "--restarts", "1"},
                           {}, 120s);
  ASSERT_EQ(train.rc, 0) << Describe(train);
  const fs::path camp = dir_ / "campaign";
  std::vector<std::string> argv = Bin("rockex", {"campaign", "--condition", "train-rocks-flat", "--trials", "1",
                                                 "--model", (dir_ / "m.pb").string(), "--controller", "scripted",
                                                 "--small", "--out", camp.string(), "--seed", "3", "--trial-timeout",
                                                 "120"},
                                      pki_);
  argv[6] = "info";  // --log-level: the services log the identity they took
  const Result run = Exec(argv, {}, 300s);
  ASSERT_EQ(run.rc, 0) << Describe(run);
  std::ifstream trials(camp / "trials.csv");
  std::string header, row;
  ASSERT_TRUE(std::getline(trials, header));
  ASSERT_TRUE(std::getline(trials, row)) << "no trial row";
  EXPECT_FALSE(std::getline(trials, header)) << "more than one trial";
  EXPECT_TRUE(row.find("STAGE_DONE") != std::string::npos || row.find("STAGE_FAILED") != std::string::npos) << row;
  EXPECT_EQ(row.find("timed out"), std::string::npos) << row;
  EXPECT_EQ(row.find("no ground truth"), std::string::npos) << row;
  // Every service authenticated as its own identity.
  for (const std::string service : {"rig_sim", "arm_driver", "mocap_bridge", "estimator", "optimizer"}) {
    const std::string log = test::ReadFile((camp / "logs" / (service + ".log")).string());
    EXPECT_NE(log.find("DDS Security: identity " + rig_ + "/" + service), std::string::npos) << service << ":\n"
                                                                                              << log.substr(0, 2000);
  }
  const std::string model_log = test::ReadFile((camp / "logs" / "model_server.log").string());
  EXPECT_NE(model_log.find("DDS Security: identity compute/model_server"), std::string::npos) << model_log.substr(0, 2000);
}

}  // namespace
}  // namespace rockex
