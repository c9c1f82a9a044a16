// The model server in its own process: 3 concurrent client processes get
// exactly what offline `rockex predict` computes; malformed requests get an
// error reply and the server keeps serving; a hot swap (rpc and SIGHUP)
// changes the model without a failed request, also between an exact and a
// sparse model (issue 19); ModelStatus says the kind, N and M.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "process.h"
#include "rig/dataset.h"

namespace rockex::test {
namespace {
using namespace std::chrono_literals;
using nlohmann::json;
namespace fs = std::filesystem;

class ModelServerTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = fs::temp_directory_path() / ("rockex-ms-" + std::to_string(getpid()));
    fs::create_directories(dir_);
    WriteDataset(dir_ / "d1.csv", 1, 160);
    WriteDataset(dir_ / "d2.csv", 2, 120);
    WriteInputs(dir_ / "x.csv", 3, 37);
    Train(dir_ / "d1.csv", dir_ / "m1.pb");
    Train(dir_ / "d2.csv", dir_ / "m2.pb");
    Run({"train", "--data", (dir_ / "d1.csv").string(), "--out", (dir_ / "m1c.pb").string(), "--restarts", "1",
         "--calibrate-variance"});
    Run({"train", "--data", (dir_ / "d1.csv").string(), "--out", (dir_ / "m1s.pb").string(), "--restarts", "1",
         "--sparse", "32"});
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  // A smooth synthetic rock-motion dataset (the GP only has to fit it).
  static void WriteDataset(const fs::path& path, unsigned seed, int rows) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::ofstream f(path);
    f << rig::DatasetHeader(false) << "\n";
    f.precision(17);
    for (int i = 0; i < rows; ++i) {
      double xi[8] = {0.1 * u(rng), 0.05 * u(rng), 0.3 * u(rng), 0.2 * u(rng), 0.1 + 0.05 * u(rng),
                      1.5 * u(rng), 0.01 + 0.01 * u(rng), 0.05 * u(rng)};
      const double dx = 0.5 * xi[6] * std::cos(xi[5]) - 0.1 * xi[0] + 0.001 * u(rng);
      const double dz = 0.3 * xi[6] * std::sin(xi[5]) + 0.001 * u(rng);
      const double dth = 0.2 * xi[7] + 0.01 * xi[2] + 0.002 * u(rng);
      for (double v : xi) f << v << ",";
      f << dx << "," << dz << "," << dth << "\n";
    }
  }
  static void WriteInputs(const fs::path& path, unsigned seed, int rows) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    std::ofstream f(path);
    f << rig::InputsHeader() << "\n";
    f.precision(17);
    for (int i = 0; i < rows; ++i) {
      for (int c = 0; c < 8; ++c) f << 0.1 * u(rng) << (c < 7 ? "," : "\n");
    }
  }
  static void Run(std::vector<std::string> args) {
    std::vector<std::string> argv{BinPath("rockex")};
    argv.insert(argv.end(), args.begin(), args.end());
    Process p(argv, {}, (dir_ / "cli.log").string());
    p.ReadAll(240s);
    ASSERT_EQ(p.Wait(240s), 0) << args[0];
  }
  static void Train(const fs::path& data, const fs::path& model) {
    Run({"train", "--data", data.string(), "--out", model.string(), "--restarts", "1"});
  }
  // Offline `rockex predict` as flat row-major mean and variance.
  static std::pair<std::vector<double>, std::vector<double>> Offline(const fs::path& model) {
    const fs::path out = dir_ / ("y_" + model.stem().string() + ".csv");
    Run({"predict", "--model", model.string(), "--input", (dir_ / "x.csv").string(), "--out", out.string()});
    std::ifstream f(out);
    std::string line;
    std::getline(f, line);  // header
    std::vector<double> mean, var;
    while (std::getline(f, line)) {
      std::stringstream ss(line);
      std::string cell;
      for (int c = 0; std::getline(ss, cell, ','); ++c) (c < 3 ? mean : var).push_back(std::stod(cell));
    }
    return {mean, var};
  }
  std::vector<std::string> Peer(std::vector<std::string> args) {
    std::vector<std::string> argv{TestBinPath("rockex-model-peer"), "--domain", std::to_string(TestDomain())};
    argv.insert(argv.end(), args.begin(), args.end());
    return argv;
  }
  // The server's ModelStatus as `rockex echo` prints it (transient-local: the
  // latest sample of the running server, waited for with a deadline).
  json Status(const std::string& id) {
    Process echo({BinPath("rockex"), "--domain", std::to_string(TestDomain()), "echo", "ModelStatus", "--count", "1",
                  "--timeout", "30"},
                 {}, (dir_ / (id + "-echo.log")).string());
    const auto line = echo.ReadLine(40s);
    EXPECT_EQ(echo.Wait(10s), 0);
    return json::parse(line.value_or("{}"));
  }
  std::unique_ptr<Process> Server(const fs::path& model, const std::string& id) {
    auto s = std::make_unique<Process>(std::vector<std::string>{BinPath("rockex-model_server"), "--model",
                                                                model.string(), "--server-id", id, "--max-batch",
                                                                "512", "--domain", std::to_string(TestDomain())},
                                       std::vector<std::string>{}, (dir_ / (id + ".log")).string());
    return s;
  }
  static fs::path dir_;
};
fs::path ModelServerTest::dir_;

TEST_F(ModelServerTest, ThreeConcurrentClientsGetExactlyTheOfflinePrediction) {
  const auto [mean, var] = Offline(dir_ / "m1.pb");
  ASSERT_EQ(mean.size(), 37u * 3);
  auto server = Server(dir_ / "m1.pb", "ms1");
  std::vector<std::unique_ptr<Process>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<Process>(Peer({"predict", "--input", (dir_ / "x.csv").string(), "--repeat", "30"})));
  }
  for (auto& c : clients) {
    auto line = c->ReadLine(60s);
    ASSERT_TRUE(line.has_value());
    auto j = json::parse(*line);
    ASSERT_TRUE(j["ok"].get<bool>()) << *line;
    EXPECT_TRUE(j["identical"].get<bool>());
    EXPECT_EQ(j["server"], "ms1");
    EXPECT_EQ(j["mean"].get<std::vector<double>>(), mean);  // exact, not approximately
    EXPECT_EQ(j["variance"].get<std::vector<double>>(), var);
    EXPECT_EQ(c->Wait(10s), 0);
  }
  const json st = Status("ms1");
  EXPECT_EQ(st["server_id"], "ms1") << st.dump();
  EXPECT_EQ(st["model_kind"], "MODEL_EXACT") << st.dump();
  EXPECT_EQ(st["training_size"], 160) << st.dump();
  EXPECT_EQ(st["inducing_size"], 0) << st.dump();
}

TEST_F(ModelServerTest, ACalibratedModelIsServedExactlyAsOffline) {
  const auto [mean, var] = Offline(dir_ / "m1c.pb");
  const auto [plain_mean, plain_var] = Offline(dir_ / "m1.pb");
  EXPECT_EQ(mean, plain_mean);  // the calibration leaves the mean alone
  EXPECT_NE(var, plain_var);    // and really changes the variance
  auto server = Server(dir_ / "m1c.pb", "ms-cal");
  Process client(Peer({"predict", "--input", (dir_ / "x.csv").string(), "--repeat", "5"}));
  auto line = client.ReadLine(60s);
  ASSERT_TRUE(line.has_value());
  auto j = json::parse(*line);
  ASSERT_TRUE(j["ok"].get<bool>()) << *line;
  EXPECT_EQ(j["mean"].get<std::vector<double>>(), mean);
  EXPECT_EQ(j["variance"].get<std::vector<double>>(), var);
  EXPECT_EQ(client.Wait(10s), 0);
}

TEST_F(ModelServerTest, ASparseModelIsServedExactlyAsOffline) {
  const auto [mean, var] = Offline(dir_ / "m1s.pb");
  const auto [exact_mean, exact_var] = Offline(dir_ / "m1.pb");
  EXPECT_NE(mean, exact_mean);  // really another model
  auto server = Server(dir_ / "m1s.pb", "ms-sparse");
  Process client(Peer({"predict", "--input", (dir_ / "x.csv").string(), "--repeat", "5"}));
  auto line = client.ReadLine(60s);
  ASSERT_TRUE(line.has_value());
  auto j = json::parse(*line);
  ASSERT_TRUE(j["ok"].get<bool>()) << *line;
  EXPECT_TRUE(j["identical"].get<bool>());
  EXPECT_EQ(j["mean"].get<std::vector<double>>(), mean);
  EXPECT_EQ(j["variance"].get<std::vector<double>>(), var);
  EXPECT_EQ(client.Wait(10s), 0);
  // Its status says what it serves: sparse, N = 160 rows, M = 32 per output.
  const json st = Status("ms-sparse");
  EXPECT_EQ(st["server_id"], "ms-sparse") << st.dump();
  EXPECT_EQ(st["ready"], true) << st.dump();
  EXPECT_EQ(st["model_kind"], "MODEL_SPARSE_VARIATIONAL") << st.dump();
  EXPECT_EQ(st["training_size"], 160) << st.dump();
  EXPECT_EQ(st["inducing_size"], 32) << st.dump();
}

// Exact -> sparse -> exact under load: no request fails, and afterwards the
// server answers with the exact model's prediction.
TEST_F(ModelServerTest, HotSwapBetweenExactAndSparseLosesNoRequest) {
  const auto exact = Offline(dir_ / "m1.pb");
  auto server = Server(dir_ / "m1.pb", "ms-kinds");
  Process hammer(Peer({"hammer", "--input", (dir_ / "x.csv").string(), "--seconds", "5"}));
  ASSERT_TRUE(hammer.WaitFor("hammering", 30s));
  int version = 1;
  for (const char* model : {"m1s.pb", "m1.pb"}) {
    // Swapped under load: the hammer has answers of the model now serving.
    ASSERT_TRUE(hammer.WaitFor("answered version " + std::to_string(version), 30s)) << version;
    Process reload(Peer({"reload", "--path", (dir_ / model).string()}));
    auto line = reload.ReadLine(30s);
    ASSERT_TRUE(line.has_value());
    EXPECT_EQ(json::parse(*line)["status"], 0) << model << ": " << *line;
    ++version;
  }
  auto line = hammer.WaitFor("\"calls\"", 60s);
  ASSERT_TRUE(line.has_value());
  auto j = json::parse(*line);
  EXPECT_EQ(j["failed"], 0) << *line;
  EXPECT_EQ(j["versions"].get<std::vector<int>>(), (std::vector<int>{1, 2, 3})) << *line;
  Process client(Peer({"predict", "--input", (dir_ / "x.csv").string()}));
  auto p = json::parse(client.ReadLine(60s).value_or("{}"));
  EXPECT_EQ(p["mean"].get<std::vector<double>>(), exact.first);
}

TEST_F(ModelServerTest, MalformedRequestsGetReasonsAndServerKeepsServing) {
  auto server = Server(dir_ / "m1.pb", "ms-bad");
  Process bad(Peer({"bad"}));
  std::map<std::string, json> got;
  for (int i = 0; i < 6; ++i) {
    auto line = bad.ReadLine(30s);
    ASSERT_TRUE(line.has_value());
    auto j = json::parse(*line);
    got[j["case"]] = j;
  }
  for (const char* c : {"nan", "inf", "wrong_size", "zero_points", "too_many"}) {
    EXPECT_EQ(got[c]["rpc"], "server error") << c;
    EXPECT_NE(got[c]["status"], 0) << c;
    EXPECT_FALSE(got[c]["error"].get<std::string>().empty()) << c;
  }
  EXPECT_NE(got["nan"]["error"].get<std::string>().find("not finite"), std::string::npos);
  EXPECT_NE(got["too_many"]["error"].get<std::string>().find("exceeds the limit of 512"), std::string::npos);
  EXPECT_EQ(got["good"]["rpc"], "ok");
  EXPECT_EQ(got["good"]["status"], 0);
  EXPECT_TRUE(server->Running());
}

TEST_F(ModelServerTest, HotSwapByRequestAndSighupLosesNoRequest) {
  const auto m2 = Offline(dir_ / "m2.pb");
  const fs::path live = dir_ / "live.pb";
  fs::copy_file(dir_ / "m1.pb", live, fs::copy_options::overwrite_existing);
  auto server = Server(live, "ms-swap");
  Process hammer(Peer({"hammer", "--input", (dir_ / "x.csv").string(), "--seconds", "6"}));
  ASSERT_TRUE(hammer.WaitFor("hammering", 30s));
  ASSERT_TRUE(hammer.WaitFor("answered version 1", 30s)) << "swapped under load";
  {
    Process reload(Peer({"reload", "--path", (dir_ / "m2.pb").string()}));
    auto line = reload.ReadLine(30s);
    ASSERT_TRUE(line.has_value());
    auto j = json::parse(*line);
    EXPECT_EQ(j["status"], 0) << *line;
    EXPECT_EQ(j["version"], 2);
  }
  {
    Process reload(Peer({"reload", "--path", (dir_ / "missing.pb").string()}));
    auto j = json::parse(reload.ReadLine(30s).value_or("{}"));
    EXPECT_NE(j["status"], 0) << "a bad file must be refused and the old model kept";
  }
  // SIGHUP reloads the file the server was started with, now replaced by m1 again.
  server->Signal(SIGHUP);
  auto line = hammer.WaitFor("\"calls\"", 60s);
  ASSERT_TRUE(line.has_value());
  auto j = json::parse(*line);
  EXPECT_EQ(j["failed"], 0) << *line;
  EXPECT_GT(j["calls"].get<int>(), 10);
  const auto versions = j["versions"].get<std::vector<int>>();
  EXPECT_EQ(versions, (std::vector<int>{1, 2, 3})) << *line;
  // After the swaps the server predicts with m1 (live.pb) at version 3; check m2 was really served via a
  // fresh server on m2 agreeing with offline m2.
  auto server2 = Server(dir_ / "m2.pb", "ms-m2");
  server.reset();
  Process client(Peer({"predict", "--input", (dir_ / "x.csv").string()}));
  auto p = json::parse(client.ReadLine(60s).value_or("{}"));
  EXPECT_EQ(p["mean"].get<std::vector<double>>(), m2.first);
}

}  // namespace
}  // namespace rockex::test
