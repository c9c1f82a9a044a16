// Raw CDR samples: what a raw reader takes decodes back to the sample
// written, a raw writer republishes it unchanged, and malformed bytes are an
// error value, never a crash.
#include <gtest/gtest.h>
#include <unistd.h>

#include <random>

#include "dds/endpoint.h"
#include "dds/json.h"
#include "dds/raw.h"
#include "process.h"

namespace rockex::dds {
namespace {
using namespace std::chrono_literals;

int Domain() { return test::TestDomain(); }  // tests/integration/support: locked, never shared

TEST(RawCdr, TakenBytesDecodeAndRepublishFieldForField) {
  Participant p(Domain());
  Writer<rockex_BucketState> w(p, "rig/raw", profile::Sensor(16));
  RawReader raw(p, TopicTraits<rockex_BucketState>::Descriptor(), "BucketState", "rig/raw", profile::Sensor(16));
  Owned<rockex_BucketState> s;
  s->stamp_ns = 123;
  s->x_m = 0.25;
  s->mode = rockex_BUCKET_MOVING;
  CopyString(s->reason, "pushing");
  ASSERT_TRUE(w.WaitForReaders(1, 5s));
  w.Write(*s);
  ASSERT_TRUE(raw.condition() > 0);
  std::vector<RawSample> got;
  for (int i = 0; i < 200 && got.empty(); ++i) {
    got = raw.Take();
    if (got.empty()) std::this_thread::sleep_for(10ms);
  }
  ASSERT_EQ(got.size(), 1u);
  ASSERT_GE(got[0].cdr.size(), 4u);
  Owned<rockex_BucketState> back;
  std::string why;
  ASSERT_TRUE(DecodeCdr(got[0].cdr, back, &why)) << why;
  EXPECT_EQ(ToJson(*back), ToJson(*s));

  // Republished bytes arrive as the same sample on another partition.
  RawWriter rw(p, TopicTraits<rockex_BucketState>::Descriptor(), "BucketState", "rig/replay", profile::Sensor(16));
  Reader<rockex_BucketState> r(p, "rig/replay", profile::Sensor(16));
  ASSERT_TRUE(r.WaitForWriters(1, 5s));
  rw.Write(got[0].cdr);
  ASSERT_TRUE(r.WaitForData(5s));
  auto again = r.TakeValid();
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(ToJson(*again[0]), ToJson(*s));
}

TEST(RawCdr, MalformedBytesAreRefusedWithAReason) {
  Owned<rockex_PredictReply> out;
  std::string why;
  EXPECT_FALSE(DecodeCdr(std::vector<uint8_t>{0, 1}, out, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_FALSE(DecodeCdr(std::vector<uint8_t>{0x12, 0x34, 0, 0, 1, 2, 3, 4}, out, &why));
  // A sequence length far beyond the bytes present.
  std::vector<uint8_t> bad = {0, 1, 0, 0};
  for (int i = 0; i < 16; ++i) bad.push_back(0);            // client_id, seq
  for (int i = 0; i < 4; ++i) bad.push_back(i == 0 ? 1 : 0);  // string length 1
  bad.push_back(0);
  for (int i = 0; i < 3; ++i) bad.push_back(0);
  for (int i = 0; i < 4; ++i) bad.push_back(0xff);  // status, then garbage
  EXPECT_FALSE(DecodeCdr(bad, out, &why));
  // Random garbage never crashes.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<uint8_t> g(4 + rng() % 300);
    for (auto& b : g) b = static_cast<uint8_t>(rng());
    g[0] = 0;
    g[1] = 1;
    Owned<rockex_PredictReply> o;
    DecodeCdr(g, o, &why);
  }
}

}  // namespace
}  // namespace rockex::dds
