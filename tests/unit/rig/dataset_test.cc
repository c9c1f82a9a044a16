// Dataset CSV: parse, round trip, and every rejection with its line number.
#include "rig/dataset.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rockex::rig {
namespace {

const std::string kHeader = "x_rb,z_rb,theta_r,theta_b,lambda_r,phi,dL_b,dtheta_b,dx_rb,dz_rb,dtheta_r";
const std::string kRow = "-0.1,0.02,0.1,0.5,0.08,0.3,0.015,-0.05,0.004,0.001,0.02";

int ErrorLine(const std::string& text, std::string* reason = nullptr, Eigen::Index min_rows = 1) {
  try {
    ParseDataset(text, "d.csv", min_rows);
  } catch (const DatasetError& e) {
    if (reason != nullptr) *reason = e.what();
    return e.line();
  }
  return -1;
}

TEST(DatasetTest, ParsesRowsAndOptionalColumns) {
  const Dataset d = ParseDataset(kHeader + "\n" + kRow + "\r\n\n" + kRow + "\n");
  ASSERT_EQ(d.size(), 2);
  EXPECT_FALSE(d.has_episodes());
  EXPECT_DOUBLE_EQ(d.inputs(0, 0), -0.1);
  EXPECT_DOUBLE_EQ(d.inputs(1, 7), -0.05);
  EXPECT_DOUBLE_EQ(d.outputs(0, 2), 0.02);
  EXPECT_EQ(d.content_hash.rfind("fnv1a64:", 0), 0u);

  const Dataset e = ParseDataset(kHeader + ",episode,rock_id\n" + kRow + ",3,rock_A\n" + kRow + ",4,big rock\n");
  ASSERT_TRUE(e.has_episodes());
  EXPECT_EQ(e.episode[1], 4);
  EXPECT_EQ(e.rock_id[0], "rock_A");
  EXPECT_EQ(e.rock_id[1], "big rock");
}

TEST(DatasetTest, RoundTripIsExact) {
  Dataset d;
  d.inputs = Eigen::MatrixXd::Random(5, 8) * 0.1;
  d.outputs = Eigen::MatrixXd::Random(5, 3) * 1e-3;
  d.episode = {0, 0, 1, 1, 2};
  d.rock_id = {"a", "a", "b", "b", "c"};
  const auto path = (std::filesystem::temp_directory_path() / "rockex_dataset_test.csv").string();
  WriteDataset(d, path);
  const Dataset back = ReadDataset(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.inputs, d.inputs);
  EXPECT_EQ(back.outputs, d.outputs);
  EXPECT_EQ(back.episode, d.episode);
  EXPECT_EQ(back.rock_id, d.rock_id);
}

// A 20 MB header line gives a short error line; a binary file no control byte.
TEST(DatasetTest, ErrorsQuoteAShortEscapedPrefix) {
  std::string why;
  EXPECT_EQ(ErrorLine(std::string(20'000'000, 'h') + "\n" + kRow + "\n", &why), 1);
  EXPECT_LT(why.size(), 300u) << why.substr(0, 400);
  EXPECT_NE(why.find("wrong header 'hhhh"), std::string::npos) << why;
  EXPECT_NE(why.find("(20000000 bytes)"), std::string::npos) << why;
  EXPECT_NE(why.find("expected '" + kHeader + "'"), std::string::npos) << why;

  std::string binary;
  for (int i = 0; i < 100000; ++i) binary += static_cast<char>((i * 131 + 7) & 0xff);
  EXPECT_GE(ErrorLine(binary, &why), 1);
  EXPECT_LT(why.size(), 300u);
  for (const char c : why) EXPECT_TRUE(c >= 0x20 && c < 0x7f) << static_cast<int>(c);

  const std::string cell(5'000'000, '9');
  EXPECT_EQ(ErrorLine(kHeader + "\n-0.1,0.02,0.1,0.5,0.08,0.3,0.015,-0.05,0.004,0.001," + cell + "x\n", &why), 2);
  EXPECT_LT(why.size(), 300u) << why.substr(0, 400);
  EXPECT_NE(why.find("(5000001 bytes) is not a number"), std::string::npos) << why;
}

// A directory is named as one, not read as an empty file ("no header").
TEST(DatasetTest, ADirectoryIsNamedAsOne) {
  const std::string dir = std::filesystem::temp_directory_path().string();
  for (auto read : {+[](const std::string& p) { ReadDataset(p); }, +[](const std::string& p) { ReadInputs(p); }}) {
    try {
      read(dir);
      ADD_FAILURE() << "a directory was read";
    } catch (const DatasetError& e) {
      EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find("no header"), std::string::npos) << e.what();
    }
  }
}

TEST(DatasetTest, RejectionsNameTheLine) {
  std::string why;
  EXPECT_EQ(ErrorLine("x_rb,z_rb\n" + kRow + "\n", &why), 1);
  EXPECT_NE(why.find("wrong header"), std::string::npos) << why;
  EXPECT_NE(why.find("d.csv:1"), std::string::npos) << why;

  EXPECT_EQ(ErrorLine(kHeader + "\n" + kRow + "\n" + kRow + ",7\n", &why), 3);
  EXPECT_NE(why.find("12 cells, expected 11"), std::string::npos) << why;

  EXPECT_EQ(ErrorLine(kHeader + "\n" + kRow + "\n\n-0.1,abc,0.1,0.5,0.08,0.3,0.015,-0.05,0.004,0.001,0.02\n", &why), 4);
  EXPECT_NE(why.find("column z_rb: 'abc' is not a number"), std::string::npos) << why;

  EXPECT_EQ(ErrorLine(kHeader + "\n-0.1,0.02,nan,0.5,0.08,0.3,0.015,-0.05,0.004,0.001,0.02\n", &why), 2);
  EXPECT_NE(why.find("theta_r"), std::string::npos) << why;
  EXPECT_EQ(ErrorLine(kHeader + "\n-0.1,0.02,0.1,inf,0.08,0.3,0.015,-0.05,0.004,0.001,0.02\n"), 2);
  EXPECT_EQ(ErrorLine(kHeader + "\n-0.1,0.02,0.1,1e999,0.08,0.3,0.015,-0.05,0.004,0.001,0.02\n"), 2);
  EXPECT_EQ(ErrorLine(kHeader + "\n-0.1,,0.1,0.5,0.08,0.3,0.015,-0.05,0.004,0.001,0.02\n", &why), 2);
  EXPECT_NE(why.find("empty cell"), std::string::npos) << why;
  EXPECT_EQ(ErrorLine(kHeader + "\n0.1x,0.02,0.1,0.5,0.08,0.3,0.015,-0.05,0.004,0.001,0.02\n"), 2);

  EXPECT_EQ(ErrorLine(kHeader + ",episode,rock_id\n" + kRow + ",1.5,r\n", &why), 2);
  EXPECT_NE(why.find("episode"), std::string::npos) << why;

  EXPECT_EQ(ErrorLine(kHeader + "\n" + kRow + "\n", &why, 5), 0);
  EXPECT_NE(why.find("too few rows: 1, need at least 5"), std::string::npos) << why;
  EXPECT_EQ(ErrorLine("", &why), 1);
}

TEST(DatasetTest, MissingFileIsADatasetError) {
  try {
    ReadDataset("/nonexistent/data.csv");
    FAIL();
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.line(), 0);
    EXPECT_NE(std::string(e.what()).find("/nonexistent/data.csv"), std::string::npos);
  }
}

TEST(DatasetTest, InputFiles) {
  const Eigen::MatrixXd x = ParseInputs(InputsHeader() + "\n1,2,3,4,5,6,7,8\n");
  ASSERT_EQ(x.rows(), 1);
  EXPECT_EQ(x(0, 7), 8.0);
  EXPECT_EQ(InputsHeader(), "x_rb,z_rb,theta_r,theta_b,lambda_r,phi,dL_b,dtheta_b");
  EXPECT_EQ(DatasetHeader(false), kHeader);
  EXPECT_THROW(ParseInputs(kHeader + "\n" + kRow + "\n"), DatasetError);
  EXPECT_THROW(ParseInputs(InputsHeader() + "\n1,2,3,4,5,6,7\n"), DatasetError);
}

TEST(DatasetTest, FirstRowsKeepsTheHeadWithItsEpisodes) {
  const std::string ep = kHeader + ",episode,rock_id\n";
  std::string text = ep;
  for (int i = 0; i < 5; ++i) text += kRow + "," + std::to_string(i / 2 + 1) + ",rock" + std::to_string(i) + "\n";
  const Dataset d = ParseDataset(text);
  const Dataset head = FirstRows(d, 3);
  ASSERT_EQ(head.size(), 3);
  EXPECT_EQ(head.inputs, d.inputs.topRows(3));
  EXPECT_EQ(head.outputs, d.outputs.topRows(3));
  EXPECT_EQ(head.episode, (std::vector<std::int64_t>{1, 1, 2}));
  EXPECT_EQ(head.rock_id, (std::vector<std::string>{"rock0", "rock1", "rock2"}));
  EXPECT_TRUE(head.content_hash.empty());
  EXPECT_EQ(FirstRows(d, 99).size(), 5);
  EXPECT_EQ(FirstRows(d, 0).size(), 0);
  EXPECT_THROW(FirstRows(d, -1), std::invalid_argument);
  // Without episode columns the head has none either.
  const Dataset plain = ParseDataset(kHeader + "\n" + kRow + "\n" + kRow + "\n");
  EXPECT_FALSE(FirstRows(plain, 1).has_episodes());
}

}  // namespace
}  // namespace rockex::rig
