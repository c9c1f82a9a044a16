// Seeded mutation fuzzer for ParseFrameOfData and the command channel's
// parsers (ParseServerInfo, ParseModelDefinitions), built with ASan+UBSan:
// starts from valid datagrams of every version and mutates (bit flips, byte
// sets, interesting int32s, inserts, deletes, truncation, splices,
// header-size fix-ups) for ROCKEX_FUZZ_SECONDS (default 60) seconds in all,
// two thirds on frames, one third on the command channel. Fails on any
// sanitizer report, and on a decoded frame the encoder does not give back.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <random>

#include "natnet/command.h"
#include "natnet/frame_encoder.h"
#include "natnet/frame_parser.h"
#include "natnet_seeds.h"

namespace rockex::natnet {
namespace {

double FuzzSeconds() {
  const char* env = std::getenv("ROCKEX_FUZZ_SECONDS");
  if (env == nullptr || *env == '\0') return 60.0;
  const double s = std::atof(env);
  return s > 0.0 ? s : 60.0;
}

void Mutate(std::vector<uint8_t>& d, const std::vector<uint8_t>& other, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) { return n == 0 ? std::size_t{0} : static_cast<std::size_t>(rng() % n); };
  const int n_mutations = 1 + static_cast<int>(rng() % 4);
  for (int m = 0; m < n_mutations; ++m) {
    switch (rng() % 9) {
      case 0:  // flip a bit
        if (!d.empty()) d[pick(d.size())] ^= static_cast<uint8_t>(1u << (rng() % 8));
        break;
      case 1:  // set a byte
        if (!d.empty()) d[pick(d.size())] = static_cast<uint8_t>(rng());
        break;
      case 2: {  // interesting int32 at a random offset
        static const uint32_t kInteresting[] = {0u, 1u, 2u, 38u, 255u, 256u, 1000u, 1001u, 10000u, 0x7FFFFFFFu,
                                                0x80000000u, 0xFFFFFFFFu, 0xFFFFFFFEu};
        if (d.size() >= 4) {
          const std::size_t at = pick(d.size() - 3);
          const uint32_t v = kInteresting[rng() % std::size(kInteresting)];
          for (int i = 0; i < 4; ++i) d[at + i] = static_cast<uint8_t>(v >> (8 * i));
        }
        break;
      }
      case 3: {  // insert random bytes
        const std::size_t n = 1 + pick(16);
        const std::size_t at = pick(d.size() + 1);
        std::vector<uint8_t> ins(n);
        for (auto& b : ins) b = static_cast<uint8_t>(rng());
        d.insert(d.begin() + static_cast<std::ptrdiff_t>(at), ins.begin(), ins.end());
        break;
      }
      case 4:  // delete a range
        if (!d.empty()) {
          const std::size_t at = pick(d.size());
          const std::size_t n = std::min(d.size() - at, 1 + pick(16));
          d.erase(d.begin() + static_cast<std::ptrdiff_t>(at), d.begin() + static_cast<std::ptrdiff_t>(at + n));
        }
        break;
      case 5:  // truncate
        d.resize(pick(d.size() + 1));
        break;
      case 6: {  // splice in a piece of another seed
        if (other.empty()) break;
        const std::size_t from = pick(other.size());
        const std::size_t n = std::min(other.size() - from, 1 + pick(64));
        const std::size_t at = pick(d.size() + 1);
        d.insert(d.begin() + static_cast<std::ptrdiff_t>(at), other.begin() + static_cast<std::ptrdiff_t>(from),
                 other.begin() + static_cast<std::ptrdiff_t>(from + n));
        break;
      }
      case 7:  // duplicate a 38-byte block (a rigid body's worth)
        if (d.size() > 40) {
          const std::size_t at = pick(d.size() - 38);
          std::vector<uint8_t> block(d.begin() + static_cast<std::ptrdiff_t>(at),
                                     d.begin() + static_cast<std::ptrdiff_t>(at + 38));
          d.insert(d.begin() + static_cast<std::ptrdiff_t>(at), block.begin(), block.end());
        }
        break;
      default:  // random garbage of random length
        d.resize(pick(512));
        for (auto& b : d) b = static_cast<uint8_t>(rng());
        if (d.size() >= 2 && rng() % 2 == 0) {
          d[0] = kMessageFrameOfData;
          d[1] = 0;
        }
        break;
    }
  }
  // Most of the time make the header agree with the length, so mutants get
  // past the header checks into the body.
  if (rng() % 4 != 0) testing::PatchPayloadSize(d);
}

TEST(FrameFuzz, ParserSurvivesMutatedInput) {
  const auto seeds = testing::SeedDatagrams();
  std::vector<NatNetVersion> versions = testing::SeedVersions();
  versions.push_back(NatNetVersion{2, 10});  // unsupported ones must be refused cleanly too
  versions.push_back(NatNetVersion{6, 0});
  std::mt19937_64 rng(20240611);
  const double seconds = FuzzSeconds() * 2.0 / 3.0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  uint64_t executions = 0;
  uint64_t decoded = 0;
  Frame frame;
  std::vector<uint8_t> reencoded;
  std::vector<uint8_t> input;
  while (std::chrono::steady_clock::now() < deadline) {
    for (int batch = 0; batch < 256; ++batch) {
      const auto& [seed_version, seed] = seeds[rng() % seeds.size()];
      input = seed;
      Mutate(input, seeds[rng() % seeds.size()].second, rng);
      // Usually the seed's own version; sometimes any other.
      const NatNetVersion version = (rng() % 4 == 0) ? versions[rng() % versions.size()] : seed_version;
      const ParseStatus status = ParseFrameOfDataInto(input, version, frame);
      ++executions;
      if (!status.ok()) {
        ASSERT_FALSE(status.Describe().empty());
        continue;
      }
      ++decoded;
      ASSERT_LE(frame.rigid_bodies.size(), static_cast<std::size_t>(ParseLimits::kMaxRigidBodies));
      if (frame.other_counts.AllZero()) {
        EncodeFrameOfDataInto(frame, version, reencoded);
        ASSERT_EQ(reencoded, input);
      }
    }
  }
  std::printf("natnet fuzz: %llu executions in %.0f s (%llu decoded as frames)\n",
              static_cast<unsigned long long>(executions), seconds, static_cast<unsigned long long>(decoded));
  RecordProperty("executions", std::to_string(executions));
  EXPECT_GT(executions, 0u);
}

// Server info and model definitions of every version: rigid bodies with and
// without markers, marker sets, cameras; the fuzzer mutates these.
std::vector<std::pair<NatNetVersion, std::vector<uint8_t>>> CommandSeeds() {
  std::vector<std::pair<NatNetVersion, std::vector<uint8_t>>> seeds;
  for (const NatNetVersion& v : testing::SeedVersions()) {
    ServerInfo info;
    info.application = "Motive";
    info.application_version = {3, 1, 0, 0};
    info.natnet = v;
    info.clock_frequency_hz = 10'000'000;
    info.data_port = 1511;
    info.multicast = true;
    info.multicast_group = {239, 255, 42, 99};
    seeds.emplace_back(v, EncodeServerInfo(info));
    ModelDefinitions d;
    d.rigid_bodies.push_back({"rock", 7, -1, {0.0f, 0.01f, 0.0f}, 4});
    d.rigid_bodies.push_back({"bucket", 2, -1, {}, 0});
    d.marker_sets = {"rock", "all"};
    d.cameras = 2;
    seeds.emplace_back(v, EncodeModelDefinitions(d, v));
  }
  return seeds;
}

TEST(FrameFuzz, CommandChannelParsersSurviveMutatedInput) {
  const auto seeds = CommandSeeds();
  std::mt19937_64 rng(20261222);
  const double seconds = FuzzSeconds() / 3.0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  uint64_t executions = 0, decoded = 0;
  std::vector<uint8_t> input;
  while (std::chrono::steady_clock::now() < deadline) {
    for (int batch = 0; batch < 256; ++batch) {
      const auto& [version, seed] = seeds[rng() % seeds.size()];
      input = seed;
      Mutate(input, seeds[rng() % seeds.size()].second, rng);
      if (rng() % 2 == 0 && input.size() >= 2) {  // keep the message id often, so the body is reached
        input[0] = seed[0];
        input[1] = seed[1];
      }
      ++executions;
      ServerInfo info;
      const ParseStatus si = ParseServerInfo(input, info);
      if (si.ok()) {
        ++decoded;
        ASSERT_LT(info.application.size(), 256u);
      } else {
        ASSERT_FALSE(si.Describe().empty());
      }
      ModelDefinitions defs;
      const ParseStatus md = ParseModelDefinitions(input, version, defs);
      if (md.ok()) {
        ++decoded;
        for (const auto& b : defs.rigid_bodies) ASSERT_LT(b.name.size(), ParseLimits::kMaxNameBytes);
      } else {
        ASSERT_FALSE(md.Describe().empty());
      }
    }
  }
  std::printf("natnet command fuzz: %llu executions in %.0f s (%llu decoded)\n",
              static_cast<unsigned long long>(executions), seconds, static_cast<unsigned long long>(decoded));
  EXPECT_GT(executions, 0u);
}

}  // namespace
}  // namespace rockex::natnet
