// The rockex binaries' messages to a user (issue 17), through the real
// binaries: `rockex trian` names the word and suggests `train` (exit 2); an
// error quoting a 20 MB header or a binary file is one short line with no
// control byte; a directory given as a dataset or model says so; `mcap
// info` prints a stamp's seconds digit for digit; the mocap bridge without
// --calibration logs the Motive Y-up transform it applies.
#include <gtest/gtest.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>

#include "process.h"
#include "recording/mcap_writer.h"
#include "rig/dataset.h"

namespace rockex {
namespace {
namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Process;

struct Result {
  int code = -1;
  std::string out, err;
};

class CliMessages : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cli_messages_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  Result Run(const std::string& binary, std::vector<std::string> args) {
    args.insert(args.begin(), test::BinPath(binary));
    const fs::path err_path = dir_ / ("stderr" + std::to_string(runs_++) + ".txt");
    Process p(args, {}, err_path.string());
    Result r;
    for (const auto& l : p.ReadAll(60s)) r.out += l + "\n";
    r.code = p.Wait(30s).value_or(-1);
    std::ifstream f(err_path);
    r.err.assign(std::istreambuf_iterator<char>(f), {});
    return r;
  }
  static void ExpectOneShortPrintableLine(const std::string& err) {
    EXPECT_LT(err.size(), 300u) << err.substr(0, 400);
    ASSERT_FALSE(err.empty());
    EXPECT_EQ(err.find('\n'), err.size() - 1) << err.substr(0, 400);  // one line
    for (std::size_t i = 0; i + 1 < err.size(); ++i) {
      const unsigned char c = static_cast<unsigned char>(err[i]);
      EXPECT_TRUE(c >= 0x20 && c < 0x7f) << "byte " << int(c) << " at " << i;
      if (!(c >= 0x20 && c < 0x7f)) break;
    }
  }

  fs::path dir_;
  int runs_ = 0;
};

TEST_F(CliMessages, AMisspeltSubcommandIsNamedWithTheNearest) {
  const Result r = Run("rockex", {"trian", "--data", "d.csv", "--out", "m.pb"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, "rockex: error: unknown command 'trian'; did you mean 'train'? (see --help)\n");
  const Result far = Run("rockex", {"--rig", "r1", "xyzzy"});
  EXPECT_EQ(far.code, 2);
  EXPECT_EQ(far.err, "rockex: error: unknown command 'xyzzy' (see --help)\n");
  const Result none = Run("rockex", {});  // no word at all: CLI11's own message
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("subcommand is required"), std::string::npos) << none.err;
}

TEST_F(CliMessages, A20MegabyteHeaderGivesOneShortLine) {
  const fs::path csv = dir_ / "big.csv";
  {
    std::ofstream f(csv);
    f << std::string(20'000'000, 'x') << "\n";
  }
  const Result r = Run("rockex", {"train", "--data", csv.string(), "--out", (dir_ / "m.pb").string()});
  EXPECT_EQ(r.code, 1);
  ExpectOneShortPrintableLine(r.err);
  EXPECT_NE(r.err.find("wrong header 'xxxx"), std::string::npos) << r.err.substr(0, 400);
  EXPECT_NE(r.err.find("(20000000 bytes)"), std::string::npos) << r.err.substr(0, 400);
}

TEST_F(CliMessages, ABinaryFileWritesNoControlByte) {
  const fs::path bin = dir_ / "binary.csv";
  {
    std::ofstream f(bin, std::ios::binary);
    for (int i = 0; i < 65536; ++i) f.put(static_cast<char>((i * 97 + 13) & 0xff));
  }
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"train", "--data", bin.string(), "--out", (dir_ / "m.pb").string()},
           {"predict", "--model", bin.string(), "--input", bin.string(), "--out", (dir_ / "y.csv").string()},
           {"model-info", "--model", bin.string()}}) {
    const Result r = Run("rockex", args);
    EXPECT_NE(r.code, 0) << args[0];
    ExpectOneShortPrintableLine(r.err);
  }
}

TEST_F(CliMessages, ADirectoryIsNamedAsOne) {
  const Result model = Run("rockex", {"model-info", "--model", dir_.string()});
  EXPECT_NE(model.code, 0);
  EXPECT_NE(model.err.find("is a directory"), std::string::npos) << model.err;
  EXPECT_EQ(model.err.find("empty"), std::string::npos) << model.err;
  const Result data = Run("rockex", {"train", "--data", dir_.string(), "--out", (dir_ / "m.pb").string()});
  EXPECT_NE(data.code, 0);
  EXPECT_NE(data.err.find("is a directory"), std::string::npos) << data.err;
  EXPECT_EQ(data.err.find("no header"), std::string::npos) << data.err;
}

TEST_F(CliMessages, McapInfoPrintsSecondsFromTheInteger) {
  const fs::path file = dir_ / "stamps.mcap";
  {
    recording::McapWriter w(file.string());
    const uint16_t ch = w.AddChannel(recording::Channel{0, 0, "/r/RockPose", "cdr", {}});
    const uint8_t byte = 0;
    w.Write(ch, 1, 1797576471656603765ull, 1797576471656603765ull, {&byte, 1});
    w.Write(ch, 2, 1797576472000000001ull, 1797576472000000001ull, {&byte, 1});
    w.Close();
  }
  const Result r = Run("rockex", {"mcap", "info", file.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  // Through a double these were 1797576471.656603813 and 1797576472.000000000.
  EXPECT_NE(r.out.find("1797576471656603765 ns (1797576471.656603765 s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("1797576472000000001 ns (1797576472.000000001 s)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("duration:  0.343396236 s"), std::string::npos) << r.out;
}

TEST_F(CliMessages, TheMocapBridgeLogsTheCalibrationItApplies) {
  const fs::path log = dir_ / "bridge.log";
  Process bridge({test::BinPath("rockex-mocap_bridge"), "--port", "0", "--domain", std::to_string(test::TestDomain()),
                  "--rig", "cli" + std::to_string(::getpid())},
                 {}, log.string());
  ASSERT_TRUE(bridge.WaitFor("listening", 20s));
  bridge.Signal(SIGTERM);
  EXPECT_EQ(bridge.Wait(10s), 0);
  std::ifstream f(log);
  const std::string text(std::istreambuf_iterator<char>(f), {});
  EXPECT_EQ(text.find("calibration identity"), std::string::npos) << text;
  // Motive Y-up: R = +90 deg about x, q = (cos 45, sin 45, 0, 0).
  EXPECT_NE(text.find("calibration motive_y_up (default: world x = mocap x, z = mocap y, y = -mocap z): "
                      "rotation_wxyz 0.707107 0.707107 0 0, translation_m 0 0 0"),
            std::string::npos)
      << text;
}

}  // namespace
}  // namespace rockex
