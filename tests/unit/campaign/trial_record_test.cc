// TrialRecord decides by rig stamps: the same messages in another
// interleaving, with at-rest truth samples present or not before the end,
// give the same trajectory, verdict sample, length estimate and counters;
// complete() waits for the truth at the final rig time and the last
// command's estimate; notes of other episodes' commands are not counted.
#include "campaign/trial_record.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <variant>

namespace rockex::campaign {
namespace {

constexpr int64_t kMs = 1'000'000;
constexpr uint32_t kEpisode = 3;

rockex_GroundTruth Truth(int64_t stamp_ns, bool at_rest, uint32_t episode = kEpisode) {
  rockex_GroundTruth t{};
  t.stamp_ns = stamp_ns;
  t.episode = episode;
  t.rock_x_m = 0.4 + 1e-9 * static_cast<double>(stamp_ns);  // a function of the stamp, as the rig's is
  t.bucket_x_m = 0.1 + 2e-10 * static_cast<double>(stamp_ns);
  t.rock_in_bucket = stamp_ns >= 5000 * kMs;
  t.rock_clearance_m = stamp_ns >= 5000 * kMs ? 0.05 : -0.01;
  t.at_rest = at_rest;
  return t;
}

rockex_ControllerState Decision(int64_t stamp_ns, uint32_t step, rockex_ControllerStage stage, uint64_t command,
                                rockex_DecisionNote note = rockex_DECISION_CONTROLLER) {
  rockex_ControllerState d{};
  d.stamp_ns = stamp_ns;
  d.episode = kEpisode;
  d.stage = stage;
  d.step = step;
  d.command_id = command;
  d.r_r_m = 0.3 - 0.01 * step;
  d.note = note;
  return d;
}

rockex_RockEstimate Estimate(uint64_t command, double length_m, rockex_EstimateNote note = rockex_ESTIMATE_UPDATED) {
  rockex_RockEstimate e{};
  e.command_id = command;
  e.mean[4] = length_m;
  e.note = note;
  e.command_seen = true;
  return e;
}

using Message = std::variant<rockex_GroundTruth, rockex_ControllerState, rockex_RockEstimate>;

// A 5-step trial: begin at 1000 ms, one command per second (ids 101..106),
// periodic truth every 80 ms, an at-rest truth at each step end, DONE at 6000 ms.
std::vector<Message> Trial(bool with_at_rest_before_end) {
  std::vector<Message> m;
  const int64_t t0 = 1000 * kMs;
  m.push_back(Truth(t0, false));
  m.push_back(Decision(t0, 0, rockex_STAGE_IDLE, 101, rockex_DECISION_SYNC));
  m.push_back(Estimate(101, 0.15, rockex_ESTIMATE_INITIALISED));
  for (int k = 1; k <= 5; ++k) {
    const int64_t start = t0 + (k - 1) * 1000 * kMs, end = start + 1000 * kMs;
    m.push_back(Decision(start, static_cast<uint32_t>(k), k < 3 ? rockex_STAGE_APPROACH : rockex_STAGE_ENGAGE,
                         101 + static_cast<uint64_t>(k)));
    for (int64_t t = start + 80 * kMs; t <= end; t += 80 * kMs) m.push_back(Truth(t, false));
    if (k < 5 && with_at_rest_before_end) m.push_back(Truth(end, true));
    m.push_back(Estimate(101 + static_cast<uint64_t>(k), 0.15 - 0.005 * k,
                         k == 4 ? rockex_ESTIMATE_NO_POSE : rockex_ESTIMATE_UPDATED));
  }
  m.push_back(Decision(6000 * kMs, 6, rockex_STAGE_DONE, 0));
  m.push_back(Truth(6000 * kMs, true));  // the verdict's sample: 6000 ms is not on the 80 ms cadence
  return m;
}

TrialRecord Feed(const std::vector<Message>& m) {
  TrialRecord r(kEpisode);
  for (const auto& x : m) {
    std::visit(
        [&](const auto& v) {
          using T = std::decay_t<decltype(v)>;
          if constexpr (std::is_same_v<T, rockex_GroundTruth>) r.OnTruth(v);
          if constexpr (std::is_same_v<T, rockex_ControllerState>) r.OnDecision(v);
          if constexpr (std::is_same_v<T, rockex_RockEstimate>) r.OnEstimate(v);
        },
        x);
  }
  return r;
}

TEST(TrialRecord, SameMessagesInAnyInterleavingGiveTheSameRecord) {
  const TrialRecord a = Feed(Trial(true));
  ASSERT_TRUE(a.complete());
  ASSERT_TRUE(a.done());
  const auto ta = a.Trajectory();
  ASSERT_FALSE(ta.empty());
  EXPECT_EQ(ta.front().t_s, 0.0);
  EXPECT_EQ(ta.back().truth.stamp_ns, 6000 * kMs) << "the verdict's sample ends the trajectory";
  EXPECT_NEAR(ta.back().t_s, 5.0, 1e-12);
  for (std::size_t i = 0; i + 1 < ta.size(); ++i) EXPECT_FALSE(ta[i].truth.at_rest) << i;
  EXPECT_EQ(ta[1].stage, rockex_STAGE_APPROACH);
  EXPECT_EQ(ta.back().stage, rockex_STAGE_DONE);
  EXPECT_DOUBLE_EQ(a.length_estimate_m(), 0.15 - 0.005 * 5);
  ASSERT_TRUE(a.final_truth());
  EXPECT_TRUE(a.final_truth()->rock_in_bucket);

  // Each stream's order kept (one writer each), interleaved at random, and
  // without the at-rest samples before the end (timing decides those).
  std::mt19937 rng(7);
  for (int rep = 0; rep < 20; ++rep) {
    const auto m = Trial(rep % 2 == 0);
    std::vector<Message> truth, dec, est, mixed;
    for (const auto& x : m) (x.index() == 0 ? truth : x.index() == 1 ? dec : est).push_back(x);
    std::size_t i = 0, j = 0, k = 0;
    while (i < truth.size() || j < dec.size() || k < est.size()) {
      const int pick = static_cast<int>(rng() % 3);
      if (pick == 0 && i < truth.size()) mixed.push_back(truth[i++]);
      if (pick == 1 && j < dec.size()) mixed.push_back(dec[j++]);
      if (pick == 2 && k < est.size()) mixed.push_back(est[k++]);
    }
    const TrialRecord b = Feed(mixed);
    ASSERT_TRUE(b.complete());
    const auto tb = b.Trajectory();
    ASSERT_EQ(ta.size(), tb.size()) << rep;
    for (std::size_t n = 0; n < ta.size(); ++n) {
      EXPECT_EQ(ta[n].t_s, tb[n].t_s) << rep << " " << n;
      EXPECT_EQ(ta[n].stage, tb[n].stage) << rep << " " << n;
      EXPECT_EQ(ta[n].truth.rock_x_m, tb[n].truth.rock_x_m) << rep << " " << n;
    }
    EXPECT_EQ(a.counters().ToString(), b.counters().ToString()) << rep;
    EXPECT_EQ(a.length_estimate_m(), b.length_estimate_m()) << rep;
  }
}

TEST(TrialRecord, CompleteWaitsForTheFinalTruthAndTheLastEstimate) {
  auto m = Trial(false);
  const Message verdict = m.back();
  m.pop_back();  // the at-rest truth at 6000 ms
  // Move the last command's estimate (106) after the DONE.
  auto it = std::find_if(m.begin(), m.end(), [](const Message& x) {
    return x.index() == 2 && std::get<rockex_RockEstimate>(x).command_id == 106;
  });
  const Message last_estimate = *it;
  m.erase(it);
  TrialRecord r = Feed(m);
  EXPECT_TRUE(r.finished());
  EXPECT_FALSE(r.complete());
  r.OnTruth(std::get<rockex_GroundTruth>(verdict));
  EXPECT_FALSE(r.complete()) << "the last command's estimate is still missing";
  r.OnEstimate(std::get<rockex_RockEstimate>(last_estimate));
  EXPECT_TRUE(r.complete());

  TrialRecord late = Feed(m);
  late.GiveUp();
  EXPECT_TRUE(late.counters().truth_late);
  EXPECT_TRUE(late.counters().estimate_late);
  EXPECT_TRUE(late.counters().Anomalous());
  EXPECT_DOUBLE_EQ(late.length_estimate_m(), 0.15 - 0.005 * 4) << "the newest estimate of this episode";
}

TEST(TrialRecord, CountsOnlyThisEpisodesNotesAndDecisions) {
  auto m = Trial(true);
  m.insert(m.begin(), Estimate(55, 0.2, rockex_ESTIMATE_PREDICT_FAILED));  // another episode's command
  m.insert(m.begin(), Truth(999 * kMs, false, kEpisode - 1));
  const TrialRecord r = Feed(m);
  const TrialCounters c = r.counters();
  EXPECT_EQ(c.estimates, 6);
  EXPECT_EQ(c.no_pose, 1);
  EXPECT_EQ(c.predict_failed, 0);
  EXPECT_EQ(c.syncs, 1);
  EXPECT_TRUE(c.Anomalous()) << "a missing step-end pose is an anomaly";
  EXPECT_EQ(c.ToString(),
            "estimates=6 no_pose=1 tracking_lost=0 gated=0 not_initialised=0 predict_failed=0 command_unseen=0 "
            "syncs=1 stale_stops=0 timeout_stops=0 arm_faults=0 truth_late=0 estimate_late=0");
  EXPECT_EQ(r.Trajectory().front().truth.stamp_ns, 1000 * kMs) << "another episode's truth is not this trial's";
  EXPECT_THROW(TrialRecord(1, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::campaign

namespace rockex::campaign {
namespace {

// The model a trial was predicted with: the versions of this episode's
// estimates (a hot swap mid-trial shows as a range); other episodes'
// estimates and version 0 (no model) do not count.
TEST(TrialRecord, ModelVersionsAreThoseOfThisEpisodesEstimates) {
  TrialRecord r(kEpisode);
  EXPECT_EQ(r.model_versions(), "");
  for (uint64_t id : {101, 102, 103}) r.OnDecision(Decision(1000 * kMs * static_cast<int64_t>(id - 100), 0,
                                                            rockex_STAGE_ENGAGE, id));
  auto versioned = [](uint64_t id, uint32_t v) {
    auto e = Estimate(id, 0.1);
    e.model_version = v;
    return e;
  };
  r.OnEstimate(versioned(55, 7));  // another episode's command
  r.OnEstimate(versioned(101, 2));
  EXPECT_EQ(r.model_versions(), "2");
  r.OnEstimate(versioned(102, 0));  // e.g. predicted without a model
  EXPECT_EQ(r.model_versions(), "2");
  r.OnEstimate(versioned(103, 3));
  EXPECT_EQ(r.model_versions(), "2-3");
}

}  // namespace
}  // namespace rockex::campaign
