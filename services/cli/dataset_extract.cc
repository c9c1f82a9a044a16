#include "cli/dataset_extract.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <optional>
#include <stdexcept>
#include <unordered_map>

#include "dds/json.h"
#include "dds/raw.h"
#include "dds/rig_convert.h"
#include "dds/sample.h"
#include "dds/types.h"
#include "recording/mcap_reader.h"
#include "rig/features.h"
#include "rig/step_sampler.h"

namespace rockex::cli {
namespace {

// "engage" for STAGE_ENGAGE: the IDL's name, lower case, without the prefix.
std::string StageName(rockex_ControllerStage s) {
  std::string name = dds::ToString(s);
  if (name.rfind("STAGE_", 0) == 0) name = name.substr(6);
  for (char& ch : name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return name;
}

}  // namespace

DatasetExtractor::DatasetExtractor(ExtractOptions options) : options_(std::move(options)) {
  if (!(options_.max_pose_gap_s > 0.0)) throw std::invalid_argument("max_pose_gap_s must be > 0");
  if (!options_.stage.empty()) {
    bool known = false;
    for (auto s : {rockex_STAGE_APPROACH, rockex_STAGE_ENGAGE, rockex_STAGE_SCOOP, rockex_STAGE_DONE,
                   rockex_STAGE_FAILED}) {
      known = known || StageName(s) == options_.stage;
    }
    if (!known) throw std::invalid_argument("unknown stage '" + options_.stage + "' (approach, engage, scoop, ...)");
  }
}

void DatasetExtractor::Add(std::string_view dds_topic, std::span<const uint8_t> cdr) {
  ++counts_.messages;
  std::string why;
  if (dds_topic == "RockPose") {
    dds::Owned<rockex_RockPose> p;
    if (!dds::DecodeCdr(cdr, p, &why)) {
      ++counts_.undecodable;
      return;
    }
    // A frame stamped before the current BEGIN is the last scene's, whenever
    // it was recorded (rig/episode_tracker.h).
    const bool previous = episodes_.has_episode() && !episodes_.InEpisode(p->stamp_ns) && segment_ > 0;
    poses_.push_back(
        Pose{previous ? segment_ - 1 : segment_, p->stamp_ns, p->x_m, p->z_m, p->theta_rad, p->tracking_valid});
  } else if (dds_topic == "BucketState") {
    dds::Owned<rockex_BucketState> s;
    if (!dds::DecodeCdr(cdr, s, &why)) {
      ++counts_.undecodable;
      return;
    }
    states_.push_back(State{s->stamp_ns, s->x_m, s->z_m, s->theta_rad, s->active_command_id,
                            s->last_completed_command_id, s->last_rejected_command_id});
  } else if (dds_topic == "BucketCommand") {
    dds::Owned<rockex_BucketCommand> c;
    if (!dds::DecodeCdr(cdr, c, &why)) {
      ++counts_.undecodable;
      return;
    }
    if (c->kind != rockex_COMMAND_RELATIVE) return;
    if (!options_.command_source.empty() && options_.command_source != c->source) return;
    ++counts_.relative_commands;
    const double length = rock_length_m_ > 0.0 ? rock_length_m_ : truth_length_m_;
    commands_.push_back(Command{segment_, c->command_id, c->dx_m, c->dz_m, c->dtheta_rad, episode_, rock_id_, length});
  } else if (dds_topic == "EpisodeEvent") {
    dds::Owned<rockex_EpisodeEvent> e;
    if (!dds::DecodeCdr(cdr, e, &why)) {
      ++counts_.undecodable;
      return;
    }
    const auto event = dds::FromDds(*e, why);
    if (!event) {
      ++counts_.undecodable;
      return;
    }
    // Only a BEGIN that begins an episode starts a segment: not a repeat,
    // not a BEGIN whose END came first.
    if (episodes_.OnEvent(*event) == rig::EpisodeChange::kBegun) {
      ++segment_;
      episode_ = e->episode;
      rock_id_ = e->rock_id;
      rock_length_m_ = e->rock_length_m;
      truth_length_m_ = 0.0;
    }
  } else if (dds_topic == "ControllerState") {
    dds::Owned<rockex_ControllerState> c;
    if (!dds::DecodeCdr(cdr, c, &why)) {
      ++counts_.undecodable;
      return;
    }
    if (c->command_id != 0) stage_of_[{segment_, c->command_id}] = StageName(c->stage);
  } else if (dds_topic == "GroundTruth") {
    dds::Owned<rockex_GroundTruth> g;
    if (!dds::DecodeCdr(cdr, g, &why)) {
      ++counts_.undecodable;
      return;
    }
    truth_length_m_ = g->rock_length_m;
  }
}

ExtractResult DatasetExtractor::Finish() const {
  ExtractResult r;
  r.counts = counts_;
  ExtractCounts& n = r.counts;

  std::vector<Pose> poses = poses_;
  auto before = [](const Pose& a, const Pose& b) {
    return a.segment != b.segment ? a.segment < b.segment : a.stamp_ns < b.stamp_ns;
  };
  std::stable_sort(poses.begin(), poses.end(), before);
  const auto gap_ns = static_cast<int64_t>(std::llround(options_.max_pose_gap_s * 1e9));
  auto first_at = [&](int64_t segment, int64_t t) {
    return std::lower_bound(poses.begin(), poses.end(), Pose{segment, t, 0, 0, 0, false}, before);
  };
  // The step-boundary pose (rig/step_sampler.h) among the segment's frames.
  auto at_boundary = [&](int64_t segment, int64_t t) {
    auto seg_first = first_at(segment, std::numeric_limits<int64_t>::min());
    auto seg_last = first_at(segment + 1, std::numeric_limits<int64_t>::min());
    return rig::SelectStepPose(seg_first, seg_last, t, gap_ns, [](const Pose& p) { return p.stamp_ns; },
                               [](const Pose& p) { return p.valid; });
  };
  auto lost_between = [&](int64_t segment, int64_t t0, int64_t t1) {
    for (auto it = first_at(segment, t0); it != poses.end() && it->segment == segment && it->stamp_ns <= t1; ++it) {
      if (!it->valid) return true;
    }
    return false;
  };

  // First state naming each id, and first completing it.
  std::unordered_map<uint64_t, std::size_t> first_named, first_completed;
  for (std::size_t i = 0; i < states_.size(); ++i) {
    const State& s = states_[i];
    for (uint64_t id : {s.active, s.completed, s.rejected}) {
      if (id != 0) first_named.emplace(id, i);
    }
    if (s.completed != 0) first_completed.emplace(s.completed, i);
  }

  std::vector<std::array<double, 11>> rows;
  for (const Command& c : commands_) {
    auto named = first_named.find(c.id);
    if (named == first_named.end() || named->second == 0) {
      ++n.incomplete;
      continue;
    }
    const State& first = states_[named->second];
    if (first.rejected == c.id && first.completed != c.id && first.active != c.id) {
      ++n.refused;
      continue;
    }
    auto done = first_completed.find(c.id);
    if (done == first_completed.end()) {
      ++n.incomplete;
      continue;
    }
    ++n.completed;
    const State& s0 = states_[named->second - 1];
    const State& s1 = states_[done->second];
    if (!(c.rock_length_m > 0.0)) {
      ++n.no_rock_length;
      continue;
    }
    const auto b0 = at_boundary(c.segment, s0.stamp_ns);
    const auto b1 = at_boundary(c.segment, s1.stamp_ns);
    if (b0.kind == rig::StepPoseKind::kNoPose || b1.kind == rig::StepPoseKind::kNoPose) {
      ++n.no_pose;
      continue;
    }
    if (b0.kind != rig::StepPoseKind::kFound || b1.kind != rig::StepPoseKind::kFound ||
        lost_between(c.segment, s0.stamp_ns, s1.stamp_ns)) {
      ++n.lost_tracking;
      continue;
    }
    std::string stage;
    if (auto it = stage_of_.find({c.segment, c.id}); it != stage_of_.end()) stage = it->second;
    if (!options_.stage.empty() && stage != options_.stage) {
      ++n.other_stage;
      continue;
    }
    const auto p0 = b0.pose, p1 = b1.pose;
    const rig::BucketAction u = rig::ToAction(rig::BucketMotion{c.dx, c.dz, c.dtheta});
    const double x_rb0 = p0->x - s0.x, z_rb0 = p0->z - s0.z;
    const double x_rb1 = p1->x - s1.x, z_rb1 = p1->z - s1.z;
    rows.push_back({x_rb0, z_rb0, p0->theta, s0.theta, c.rock_length_m, u.phi_rad, u.dL_b_m, u.dtheta_b_rad,
                    x_rb1 - x_rb0, z_rb1 - z_rb0, rig::WrapAngle(p1->theta - p0->theta)});
    r.dataset.episode.push_back(c.episode);
    r.dataset.rock_id.push_back(c.rock_id.empty() ? "unknown" : c.rock_id);
    r.step_start_ns.push_back(s0.stamp_ns);
    r.step_end_ns.push_back(s1.stamp_ns);
    r.stage.push_back(stage);
  }
  const auto m = static_cast<Eigen::Index>(rows.size());
  r.dataset.inputs.resize(m, 8);
  r.dataset.outputs.resize(m, 3);
  for (Eigen::Index i = 0; i < m; ++i) {
    for (int j = 0; j < 8; ++j) r.dataset.inputs(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(j)];
    for (int j = 0; j < 3; ++j) r.dataset.outputs(i, j) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(8 + j)];
  }
  n.rows = rows.size();
  return r;
}

std::vector<std::string> RecordingFiles(const std::string& dir) {
  if (!std::filesystem::is_directory(dir)) throw std::invalid_argument("not a directory: " + dir);
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".mcap") out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

ExtractResult ExtractDataset(const std::vector<std::string>& files, const ExtractOptions& options) {
  DatasetExtractor x(options);
  for (const auto& f : files) {
    recording::McapReader reader(f);
    std::unordered_map<uint16_t, std::string> topic_of;
    for (const auto& [id, ch] : reader.channels()) {
      auto it = ch.metadata.find("dds_topic");
      std::string t = it != ch.metadata.end() ? it->second : ch.topic.substr(ch.topic.find_last_of('/') + 1);
      topic_of[id] = t;
    }
    reader.ForEachMessage({}, [&](const recording::MessageView& m) {
      auto it = topic_of.find(m.channel_id);
      if (it != topic_of.end()) x.Add(it->second, m.data);
    });
  }
  ExtractResult r = x.Finish();
  r.counts.files = files.size();
  return r;
}

}  // namespace rockex::cli
