// The RTDE wire format: byte-exact packages from the guide's layout,
// recipes, data packages both ways, and a stream cut anywhere.
#include "rtde/protocol.h"

#include <gtest/gtest.h>

namespace rockex::rtde {
namespace {

TEST(RtdeProtocol, PackageHeaderIsBigEndianSizeThenType) {
  const auto p = EncodePackage(PackageType::kRequestProtocolVersion, EncodeU16(2));
  EXPECT_EQ(p, (std::vector<uint8_t>{0x00, 0x05, 'V', 0x00, 0x02}));
  EXPECT_EQ(EncodePackage(PackageType::kStart), (std::vector<uint8_t>{0x00, 0x03, 'S'}));
}

TEST(RtdeProtocol, SetupOutputsCarriesTheFrequencyAsADoubleThenTheNames) {
  const auto p = EncodeSetupOutputs(125.0, {"timestamp", "actual_q"});
  // 125.0 = 0x405F400000000000
  EXPECT_EQ(std::vector<uint8_t>(p.begin(), p.begin() + 8),
            (std::vector<uint8_t>{0x40, 0x5F, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00}));
  EXPECT_EQ(std::string(p.begin() + 8, p.end()), "timestamp,actual_q");
}

TEST(RtdeProtocol, SetupReplyGivesTheRecipeOrSaysWhichVariableIsUnusable) {
  const std::vector<std::string> names{"timestamp", "actual_TCP_pose", "runtime_state"};
  std::vector<uint8_t> reply{7};
  const std::string types = "DOUBLE,VECTOR6D,UINT32";
  reply.insert(reply.end(), types.begin(), types.end());
  Recipe r;
  ASSERT_FALSE(DecodeSetupReply(reply, names, r).has_value());
  EXPECT_EQ(r.id, 7);
  EXPECT_EQ(r.types, (std::vector<DataType>{DataType::kDouble, DataType::kVector6d, DataType::kUint32}));
  EXPECT_EQ(r.PayloadBytes(), 1u + 8 + 48 + 4);

  std::vector<uint8_t> bad{0};
  const std::string bad_types = "DOUBLE,NOT_FOUND,IN_USE";
  bad.insert(bad.end(), bad_types.begin(), bad_types.end());
  const auto e = DecodeSetupReply(bad, names, r);
  ASSERT_TRUE(e.has_value());
  EXPECT_NE(e->find("actual_TCP_pose NOT_FOUND"), std::string::npos) << *e;
  EXPECT_NE(e->find("runtime_state IN_USE"), std::string::npos) << *e;
  EXPECT_TRUE(DecodeSetupReply(reply, {"timestamp"}, r).has_value());  // type count mismatch
}

TEST(RtdeProtocol, DataPackagesRoundTripEveryType) {
  Recipe r;
  r.id = 3;
  r.names = {"b", "u8", "u32", "u64", "i32", "d", "v3", "v6", "v6i", "v6u"};
  r.types = {DataType::kBool,     DataType::kUint8,    DataType::kUint32,   DataType::kUint64,
             DataType::kInt32,    DataType::kDouble,   DataType::kVector3d, DataType::kVector6d,
             DataType::kVector6Int32, DataType::kVector6Uint32};
  std::vector<Value> in{Scalar(DataType::kBool, 1), Scalar(DataType::kUint8, 200), Scalar(DataType::kUint32, 4e9),
                        Scalar(DataType::kUint64, 1e15), Scalar(DataType::kInt32, -123456),
                        Scalar(DataType::kDouble, -0.125)};
  Value v3{DataType::kVector3d, {1.5, -2.5, 3.25}};
  Value v6 = Vector6({0.1, 0.2, 0.3, -0.4, -0.5, 3.14159});
  Value v6i{DataType::kVector6Int32, {-1, 2, -3, 4, -5, 6}};
  Value v6u{DataType::kVector6Uint32, {1, 2, 3, 4, 5, 4294967295.0}};
  in.insert(in.end(), {v3, v6, v6i, v6u});
  const auto payload = EncodeData(r, in);
  EXPECT_EQ(payload.size(), r.PayloadBytes());
  EXPECT_EQ(payload[0], 3);
  // INT32 -123456 = 0xFFFE1DC0, right after b, u8, u32, u64.
  EXPECT_EQ(std::vector<uint8_t>(payload.begin() + 15, payload.begin() + 19),
            (std::vector<uint8_t>{0xFF, 0xFE, 0x1D, 0xC0}));
  std::vector<Value> out;
  ASSERT_FALSE(DecodeData(r, payload, out).has_value());
  ASSERT_EQ(out.size(), in.size());
  for (std::size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(out[i].type, in[i].type);
    for (std::size_t k = 0; k < ElementCount(in[i].type); ++k) EXPECT_EQ(out[i].v[k], in[i].v[k]) << r.names[i];
  }
}

TEST(RtdeProtocol, DataOfTheWrongSizeOrRecipeIsRefused) {
  Recipe r;
  r.id = 1;
  r.names = {"d"};
  r.types = {DataType::kDouble};
  std::vector<Value> out;
  EXPECT_TRUE(DecodeData(r, std::vector<uint8_t>{1, 0, 0}, out).has_value());
  EXPECT_TRUE(DecodeData(r, std::vector<uint8_t>{2, 0, 0, 0, 0, 0, 0, 0, 0}, out).has_value());
  EXPECT_THROW(EncodeData(r, std::vector<Value>{Scalar(DataType::kInt32, 1)}), std::invalid_argument);
}

TEST(RtdeProtocol, ReaderReassemblesPackagesCutAnywhere) {
  std::vector<uint8_t> stream;
  for (int i = 0; i < 3; ++i) {
    const auto p = EncodePackage(PackageType::kDataPackage, std::vector<uint8_t>{1, static_cast<uint8_t>(i), 9});
    stream.insert(stream.end(), p.begin(), p.end());
  }
  for (std::size_t cut = 0; cut <= stream.size(); ++cut) {
    PackageReader reader;
    std::vector<Package> got;
    reader.Append(std::span(stream.data(), cut));
    while (auto p = reader.Next()) got.push_back(*p);
    reader.Append(std::span(stream.data() + cut, stream.size() - cut));
    while (auto p = reader.Next()) got.push_back(*p);
    ASSERT_EQ(got.size(), 3u) << "cut at " << cut;
    EXPECT_EQ(got[2].payload[1], 2);
    EXPECT_FALSE(reader.failed());
  }
}

TEST(RtdeProtocol, AnImpossibleSizeLosesTheFramingForGood) {
  PackageReader reader;
  reader.Append(std::vector<uint8_t>{0x00, 0x02, 'U', 0x00, 0x03, 'S'});
  EXPECT_FALSE(reader.Next().has_value());
  EXPECT_TRUE(reader.failed());
  EXPECT_NE(reader.error().find("framing lost"), std::string::npos);
  reader.Append(EncodePackage(PackageType::kStart));
  EXPECT_FALSE(reader.Next().has_value());  // stays failed: the caller reconnects

  PackageReader big;
  big.Append(std::vector<uint8_t>{0xFF, 0xFF, 'U'});
  EXPECT_FALSE(big.Next().has_value());
  EXPECT_TRUE(big.failed());
}

TEST(RtdeProtocol, ControllerVersionTextMessageAndAccepted) {
  ControllerVersion v;
  ASSERT_FALSE(DecodeControllerVersion(std::vector<uint8_t>{0, 0, 0, 5, 0, 0, 0, 15, 0, 0, 0, 2, 0, 1, 0, 0}, v));
  EXPECT_EQ(v.major, 5u);
  EXPECT_EQ(v.minor, 15u);
  EXPECT_EQ(v.build, 65536u);
  EXPECT_TRUE(DecodeControllerVersion(std::vector<uint8_t>{0, 0, 0, 5}, v).has_value());
  TextMessage m{"hello", "ctl", 2}, back;
  ASSERT_FALSE(DecodeTextMessage(EncodeTextMessage(m), back));
  EXPECT_EQ(back.message, "hello");
  EXPECT_EQ(back.source, "ctl");
  EXPECT_EQ(back.level, 2);
  EXPECT_TRUE(DecodeTextMessage(std::vector<uint8_t>{9, 'a'}, back).has_value());
  bool ok = false;
  ASSERT_FALSE(DecodeAccepted(std::vector<uint8_t>{1}, ok));
  EXPECT_TRUE(ok);
  EXPECT_TRUE(DecodeAccepted(std::vector<uint8_t>{}, ok).has_value());
}

}  // namespace
}  // namespace rockex::rtde
