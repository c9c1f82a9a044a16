#include "scene/rig_scene.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <nlohmann/json.hpp>

#include "dds/raw.h"
#include "dds/rig_convert.h"
#include "dds/sample.h"
#include "sim/bucket.h"
#include "sim/rock.h"

namespace rockex::scene {
namespace {

using nlohmann::json;

const char* StageName(int stage) {
  switch (stage) {
    case rockex_STAGE_IDLE: return "IDLE";
    case rockex_STAGE_APPROACH: return "APPROACH";
    case rockex_STAGE_ENGAGE: return "ENGAGE";
    case rockex_STAGE_SCOOP: return "SCOOP";
    case rockex_STAGE_DONE: return "DONE";
    case rockex_STAGE_FAILED: return "FAILED";
  }
  return "?";
}

json Time(int64_t ns) {
  const int64_t t = std::max<int64_t>(0, ns);
  return {{"sec", t / 1000000000}, {"nsec", t % 1000000000}};
}

json Vec(double x, double y, double z) { return {{"x", x}, {"y", y}, {"z", z}}; }
json Point(double x, double z) { return Vec(x, 0.0, z); }
json Color(double r, double g, double b, double a = 1.0) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }
// Rotation by theta (counter-clockwise from +x toward +z) about -y.
json PlanarRotation(double theta) {
  return {{"x", 0.0}, {"y", -std::sin(theta / 2)}, {"z", 0.0}, {"w", std::cos(theta / 2)}};
}
json Pose(double x, double z, double theta) { return {{"position", Point(x, z)}, {"orientation", PlanarRotation(theta)}}; }
json Identity() { return Pose(0, 0, 0); }

bool Finite(std::initializer_list<double> v) {
  return std::all_of(v.begin(), v.end(), [](double d) { return std::isfinite(d); });
}

json Entity(const std::string& id, const std::string& frame, int64_t stamp_ns, bool frame_locked) {
  return {{"timestamp", Time(stamp_ns)}, {"frame_id", frame},     {"id", id},          {"lifetime", {{"sec", 0}, {"nsec", 0}}},
          {"frame_locked", frame_locked}, {"metadata", json::array()}, {"arrows", json::array()},
          {"cubes", json::array()},      {"spheres", json::array()},   {"cylinders", json::array()},
          {"lines", json::array()},      {"triangles", json::array()}, {"texts", json::array()},
          {"models", json::array()}};
}

// foxglove.LinePrimitive: type 0 line strip, 1 line loop.
json Line(int type, const sim::Polygon2& points, const json& color, double thickness_px = 2.0) {
  json pts = json::array();
  for (const auto& p : points) pts.push_back(Point(p[0], p[1]));
  return {{"type", type},       {"pose", Identity()},   {"thickness", thickness_px}, {"scale_invariant", true},
          {"points", pts},      {"color", color},       {"colors", json::array()},   {"indices", json::array()}};
}
json LineLoop(const sim::Polygon2& polygon, const json& color, double thickness_px = 2.0) {
  return Line(1, polygon, color, thickness_px);
}

json Transform(const std::string& child, int64_t stamp_ns, double x, double z, double theta) {
  return {{"timestamp", Time(stamp_ns)}, {"parent_frame_id", kWorldFrame}, {"child_frame_id", child},
          {"translation", Point(x, z)}, {"rotation", PlanarRotation(theta)}};
}

std::string Dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

template <class T>
bool Decode(std::span<const uint8_t> cdr, T& out) {
  dds::Owned<T> v;
  std::string why;
  if (!dds::DecodeCdr(cdr, v, &why)) return false;
  std::memcpy(&out, &*v, sizeof(T));  // bounded strings only: no heap members to own
  return true;
}

// The rock of an episode: its named or random shape; a regular octagon of
// the right length when the id is none the simulator knows.
sim::Polygon2 RockShape(const std::string& id, uint64_t seed, double length_m) {
  try {
    if (id.rfind("random", 0) == 0) return sim::RandomRock(seed, length_m).vertices_m;
    return sim::ResolveRock(id, seed, length_m).vertices_m;
  } catch (const std::exception&) {
  }
  const double r = (std::isfinite(length_m) && length_m > 0 ? length_m : 0.1) / 2;
  sim::Polygon2 p;
  for (int i = 0; i < 8; ++i) p.push_back({r * std::cos(i * std::numbers::pi / 4), r * std::sin(i * std::numbers::pi / 4)});
  return p;
}

}  // namespace

std::string SceneTopic(const std::string& rig) { return "/" + rig + "/scene"; }
std::string TransformTopic(const std::string& rig) { return "/" + rig + "/tf"; }
std::string BucketFrame(const std::string& rig) { return rig + "/bucket"; }
std::string RockFrame(const std::string& rig) { return rig + "/rock"; }

RigScene::RigScene(std::string rig) : rig_(std::move(rig)) {}

RigScene::FeedResult RigScene::Feed(std::string_view topic, std::span<const uint8_t> cdr) {
  FeedResult r;
  auto bad = [&] {
    ++malformed_;
    return r;
  };
  if (topic == "BucketState") {
    rockex_BucketState v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
    if (Finite({v.x_m, v.z_m, v.theta_rad})) {
      bucket_ = v;
      r.scene_changed = r.transforms_changed = true;
    }
  } else if (topic == "RockPose") {
    rockex_RockPose v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
    if (v.tracking_valid && Finite({v.x_m, v.z_m, v.theta_rad})) {
      rock_pose_ = v;
      r.scene_changed = r.transforms_changed = true;
    }
  } else if (topic == "GroundTruth") {
    rockex_GroundTruth v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
    truth_ = v;
    if (rock_polygon_m_.empty()) rock_polygon_m_ = RockShape("", 0, v.rock_length_m);
    if (Finite({v.rock_x_m, v.rock_z_m, v.rock_theta_rad, v.rock_clearance_m})) {
      double lowest = INFINITY;
      for (const auto& p : sim::TransformPolygon({v.rock_x_m, v.rock_z_m, v.rock_theta_rad}, rock_polygon_m_)) {
        lowest = std::min(lowest, p[1]);
      }
      if (!soil_z_m_ && std::isfinite(lowest) && !v.rock_in_bucket) soil_z_m_ = lowest - v.rock_clearance_m;
    }
    r.scene_changed = true;
    r.transforms_changed = !rock_pose_.has_value();
  } else if (topic == "EpisodeEvent") {
    rockex_EpisodeEvent v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
    std::string error;
    const std::optional<rig::EpisodeEvent> event = dds::FromDds(v, error);
    if (!event) return bad();
    // Only a BEGIN that begins an episode by the one set of rules (not a
    // repeat from transient-local history, not a BEGIN whose END came first).
    if (episodes_.OnEvent(*event) == rig::EpisodeChange::kBegun) {
      rock_id_ = std::string(v.rock_id, strnlen(v.rock_id, sizeof v.rock_id));
      rock_polygon_m_ = RockShape(rock_id_, v.seed, v.rock_length_m);
      // A new scenario: what the last episode estimated and decided is void.
      estimate_.reset();
      controller_.reset();
      rock_pose_.reset();
      soil_z_m_.reset();
      // The new scene's profile, stamped like its BEGIN, may have come first.
      if (soil_profile_ && !episodes_.InEpisode(soil_profile_->stamp_ns)) soil_profile_.reset();
    }
    r.scene_changed = true;
  } else if (topic == "SoilProfile") {
    rockex_SoilProfile v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
    const bool current = !episodes_.has_episode() || episodes_.InEpisode(v.stamp_ns);
    const bool newer = !soil_profile_ || v.stamp_ns >= soil_profile_->stamp_ns;
    const bool sane = Finite({v.x0_m, v.dx_m}) && v.dx_m > 0 &&
                      std::all_of(std::begin(v.height_m), std::end(v.height_m), [](double h) { return std::isfinite(h); });
    if (current && newer && sane) {
      soil_profile_ = v;
      r.scene_changed = true;
    }
  } else if (topic == "rr/SimReset") {
    rockex_SimResetReply v{};
    if (!Decode(cdr, v)) return bad();
    if (v.status == rockex_SIM_RESET_OK && std::isfinite(v.soil_surface_z_m)) {
      soil_z_m_ = v.soil_surface_z_m;
      r.scene_changed = true;
    }
  } else if (topic == "RockEstimate") {
    rockex_RockEstimate v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
    estimate_ = v;
    r.scene_changed = true;
  } else if (topic == "ControllerState") {
    rockex_ControllerState v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
    controller_ = v;
    r.scene_changed = true;
  } else if (topic == "ArmFeedback") {
    rockex_ArmFeedback v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.stamp_ns;
  } else if (topic == "BucketCommand") {
    rockex_BucketCommand v{};
    if (!Decode(cdr, v)) return bad();
    r.stamp_ns = v.issued_ns;
  } else {
    return r;  // no rig time and nothing drawn (ArmSetpoint, rq/SimReset)
  }
  r.decoded = true;
  return r;
}

std::string RigScene::SceneUpdateJson(int64_t stamp_ns) const {
  json entities = json::array();
  if (bucket_) {
    json e = Entity("bucket", BucketFrame(rig_), bucket_->stamp_ns, true);
    for (const auto& plate : sim::DefaultBucket().plates_m) e["lines"].push_back(LineLoop(plate, Color(0.95, 0.65, 0.1)));
    e["spheres"].push_back({{"pose", Identity()}, {"size", Vec(0.01, 0.01, 0.01)}, {"color", Color(1, 1, 1)}});
    e["metadata"].push_back({{"key", "bucket_state_stamp_ns"}, {"value", std::to_string(bucket_->stamp_ns)}});
    entities.push_back(e);
  }
  const bool have_rock_pose = rock_pose_.has_value() || truth_.has_value();
  if (have_rock_pose && !rock_polygon_m_.empty()) {
    const int64_t t = rock_pose_ ? rock_pose_->stamp_ns : truth_->stamp_ns;
    json e = Entity("rock", RockFrame(rig_), t, true);
    e["lines"].push_back(LineLoop(rock_polygon_m_, Color(0.6, 0.6, 0.65), 3.0));
    e["metadata"].push_back({{"key", "rock_id"}, {"value", rock_id_}});
    entities.push_back(e);
  }
  const json soil_color = Color(0.55, 0.4, 0.25);
  if (soil_profile_) {
    const auto& p = *soil_profile_;
    sim::Polygon2 pts;
    for (std::size_t i = 0; i < std::size(p.height_m); ++i) pts.push_back({p.x0_m + static_cast<double>(i) * p.dx_m, p.height_m[i]});
    json e = Entity("soil", kWorldFrame, p.stamp_ns, false);
    e["lines"].push_back(Line(0, pts, soil_color));
    e["metadata"].push_back({{"key", "soil_profile_stamp_ns"}, {"value", std::to_string(p.stamp_ns)}});
    entities.push_back(e);
  } else if (soil_z_m_ && std::isfinite(*soil_z_m_)) {
    double x0 = -0.5, x1 = 1.5;
    if (bucket_) x0 = std::min(x0, bucket_->x_m - 0.5), x1 = std::max(x1, bucket_->x_m + 0.5);
    json e = Entity("soil", kWorldFrame, stamp_ns, false);
    e["lines"].push_back(Line(0, {{x0, *soil_z_m_}, {x1, *soil_z_m_}}, soil_color));
    entities.push_back(e);
  }
  const bool engaged = controller_ && controller_->note == rockex_DECISION_CONTROLLER;
  if (bucket_ && estimate_ && engaged && !estimate_->stale) {
    const auto& c = *controller_;
    const auto& m = estimate_->mean;
    const double bx = bucket_->x_m + c.dl_m * std::cos(c.phi_rad);
    const double bz = bucket_->z_m + c.dl_m * std::sin(c.phi_rad);
    const double px = bx + m[0] + c.predicted_mean[0];
    const double pz = bz + m[1] + c.predicted_mean[1];
    // Sigma_xz of the estimate plus the GP's predicted variance.
    const double sxx = estimate_->covariance[0] + c.predicted_variance[0];
    const double szz = estimate_->covariance[6] + c.predicted_variance[1];
    const double sxz = estimate_->covariance[1];
    if (Finite({px, pz, sxx, szz, sxz}) && sxx >= 0 && szz >= 0) {
      // Eigen-decomposition of the symmetric 2x2 covariance.
      const double tr = sxx + szz, det = sxx * szz - sxz * sxz;
      const double disc = std::sqrt(std::max(0.0, tr * tr / 4 - det));
      const double l1 = std::max(0.0, tr / 2 + disc), l2 = std::max(0.0, tr / 2 - disc);
      const double angle = 0.5 * std::atan2(2 * sxz, sxx - szz);
      const double a = 2 * std::sqrt(l1), b = 2 * std::sqrt(l2);
      sim::Polygon2 ellipse;
      for (int i = 0; i < 48; ++i) {
        const double t = 2 * std::numbers::pi * i / 48;
        const double ex = a * std::cos(t), ez = b * std::sin(t);
        ellipse.push_back({px + ex * std::cos(angle) - ez * std::sin(angle), pz + ex * std::sin(angle) + ez * std::cos(angle)});
      }
      json e = Entity("prediction", kWorldFrame, stamp_ns, false);
      e["spheres"].push_back({{"pose", Pose(px, pz, 0)}, {"size", Vec(0.012, 0.012, 0.012)}, {"color", Color(0.2, 0.6, 1.0)}});
      e["lines"].push_back(LineLoop(ellipse, Color(0.2, 0.6, 1.0, 0.9)));
      e["metadata"].push_back({{"key", "sigma_m"}, {"value", std::to_string(std::sqrt(l1))}});
      entities.push_back(e);
    }
  }
  if (bucket_ && controller_ && Finite({controller_->phi_rad, controller_->dl_m}) && controller_->dl_m > 0) {
    json e = Entity("command", kWorldFrame, stamp_ns, false);
    const double len = 10 * controller_->dl_m;
    e["arrows"].push_back({{"pose", Pose(bucket_->x_m, bucket_->z_m, controller_->phi_rad)},
                           {"shaft_length", len * 0.75},
                           {"shaft_diameter", 0.006},
                           {"head_length", len * 0.25},
                           {"head_diameter", 0.015},
                           {"color", Color(0.1, 0.9, 0.3)}});
    entities.push_back(e);
  }
  {
    std::string text = rig_;
    if (controller_) {
      char buf[256];
      std::snprintf(buf, sizeof buf, "  %s  step %u  r_R %.3f m  J %.2e", StageName(controller_->stage),
                    controller_->step, controller_->r_r_m, controller_->cost);
      text += buf;
    }
    if (estimate_) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "\nlambda %.3f m  NIS %.2f%s", estimate_->mean[4], estimate_->nis,
                    estimate_->stale ? "  (stale)" : "");
      text += buf;
    }
    double tx = 0.0, tz = 0.4;
    if (bucket_) tx = bucket_->x_m, tz = bucket_->z_m + 0.25;
    json e = Entity("stage", kWorldFrame, stamp_ns, false);
    e["texts"].push_back({{"pose", Pose(tx, tz, 0)},
                          {"billboard", true},
                          {"font_size", 14.0},
                          {"scale_invariant", true},
                          {"color", Color(1, 1, 1)},
                          {"text", text}});
    entities.push_back(e);
  }
  return Dump(json{{"deletions", json::array()}, {"entities", entities}});
}

std::vector<std::string> RigScene::FrameTransformJson() const {
  std::vector<std::string> out;
  if (bucket_) {
    out.push_back(Dump(Transform(BucketFrame(rig_), bucket_->stamp_ns, bucket_->x_m, bucket_->z_m, bucket_->theta_rad)));
  }
  if (rock_pose_) {
    out.push_back(Dump(Transform(RockFrame(rig_), rock_pose_->stamp_ns, rock_pose_->x_m, rock_pose_->z_m, rock_pose_->theta_rad)));
  } else if (truth_ && Finite({truth_->rock_x_m, truth_->rock_z_m, truth_->rock_theta_rad})) {
    out.push_back(Dump(Transform(RockFrame(rig_), truth_->stamp_ns, truth_->rock_x_m, truth_->rock_z_m, truth_->rock_theta_rad)));
  }
  return out;
}

}  // namespace rockex::scene
