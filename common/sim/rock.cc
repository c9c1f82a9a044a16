// Named and random convex rocks.
#include "sim/rock.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sim/random.h"

namespace rockex::sim {
namespace {

// Hull, centroid at the origin, scaled so the diameter is length_m.
RockSpec Normalise(std::string id, double length_m, const Polygon2& raw) {
  Polygon2 hull = ConvexHull(raw);
  const Point2 c = PolygonCentroid(hull);
  const double scale = length_m / PolygonDiameter(hull);
  for (Point2& p : hull) p = {(p[0] - c[0]) * scale, (p[1] - c[1]) * scale};
  return RockSpec{std::move(id), length_m, std::move(hull)};
}

struct NamedShape {
  const char* id;
  double length_m;
  Polygon2 raw;
};

const std::vector<NamedShape>& Shapes() {
  static const std::vector<NamedShape> shapes = [] {
    std::vector<NamedShape> s;
    s.push_back({"train_small", 0.10, {{-1.0, -0.30}, {0.2, -0.55}, {1.0, -0.10}, {0.5, 0.45}, {-0.6, 0.50}}});
    s.push_back({"train_large", 0.18,
                 {{-1.0, -0.25}, {-0.3, -0.60}, {0.7, -0.45}, {1.0, 0.10}, {0.3, 0.55}, {-0.7, 0.40}}});
    s.push_back({"other_small", 0.05, {{-1.0, -0.40}, {0.8, -0.60}, {1.0, 0.40}, {-0.5, 0.60}}});
    s.push_back({"other_flat", 0.14, {{-1.0, -0.20}, {0.9, -0.25}, {1.0, 0.15}, {-0.85, 0.25}}});
    Polygon2 round;
    for (int i = 0; i < 8; ++i) {
      const double a = 2.0 * std::numbers::pi * i / 8.0 + 0.1;
      const double r = 1.0 + 0.08 * ((i % 3) - 1);
      round.push_back({r * std::cos(a), 0.85 * r * std::sin(a)});
    }
    s.push_back({"other_round", 0.12, round});
    s.push_back({"other_large", 0.22,
                 {{-1.0, -0.10}, {-0.6, -0.50}, {0.3, -0.55}, {0.95, -0.20}, {1.0, 0.20}, {0.2, 0.50}, {-0.7, 0.35}}});
    return s;
  }();
  return shapes;
}

}  // namespace

const std::vector<std::string>& NamedRockIds() {
  static const std::vector<std::string> ids = [] {
    std::vector<std::string> v;
    for (const auto& s : Shapes()) v.emplace_back(s.id);
    return v;
  }();
  return ids;
}

RockSpec NamedRock(std::string_view id) {
  for (const auto& s : Shapes()) {
    if (id == s.id) return Normalise(s.id, s.length_m, s.raw);
  }
  throw std::invalid_argument("NamedRock: unknown rock id '" + std::string(id) + "'");
}

RockSpec RandomRock(std::uint64_t seed, double length_m) {
  if (!(length_m >= kMinRockLength_m && length_m <= kMaxRockLength_m)) {
    throw std::invalid_argument("RandomRock: length_m must be in [0.05, 0.22] m");
  }
  SplitMix64 rng(MixSeed(seed, 1));
  for (;;) {
    const int n = 5 + static_cast<int>(rng.Next() % 4);  // 5..8 vertices
    const double aspect = rng.Uniform(0.45, 0.95);
    const double phase = rng.Uniform(0.0, 2.0 * std::numbers::pi);
    Polygon2 raw;
    for (int i = 0; i < n; ++i) {
      const double a = phase + 2.0 * std::numbers::pi * (i + rng.Uniform(-0.3, 0.3)) / n;
      const double r = rng.Uniform(0.75, 1.0);
      raw.push_back({r * std::cos(a), aspect * r * std::sin(a)});
    }
    const Polygon2 hull = ConvexHull(raw);
    // Reject slivers so Box2D gets a well-conditioned polygon.
    if (hull.size() < 4 || PolygonArea(hull) < 0.3 * PolygonDiameter(hull) * PolygonDiameter(hull) * 0.25) {
      continue;
    }
    return Normalise("random_" + std::to_string(seed), length_m, hull);
  }
}

RockSpec ResolveRock(std::string_view id, std::uint64_t seed, double length_m) {
  if (id == "random") {
    if (length_m <= 0.0) {
      SplitMix64 rng(MixSeed(seed, 2));
      length_m = rng.Uniform(0.08, 0.20);
    }
    return RandomRock(seed, length_m);
  }
  return NamedRock(id);
}

void ValidateRock(const RockSpec& rock) {
  const auto& v = rock.vertices_m;
  if (v.size() < 3 || v.size() > 8) throw std::invalid_argument("rock: needs 3..8 vertices");
  if (ConvexHull(v).size() != v.size() || PolygonArea(v) <= 0.0) {
    throw std::invalid_argument("rock: vertices must be a convex counter-clockwise polygon");
  }
  const Point2 c = PolygonCentroid(v);
  if (std::hypot(c[0], c[1]) > 1e-9) throw std::invalid_argument("rock: centroid must be at the origin");
  if (!(rock.length_m >= kMinRockLength_m - 1e-12 && rock.length_m <= kMaxRockLength_m + 1e-12)) {
    throw std::invalid_argument("rock: length_m must be in [0.05, 0.22] m");
  }
  if (std::abs(PolygonDiameter(v) - rock.length_m) > 1e-6) {
    throw std::invalid_argument("rock: length_m must equal the vertices' diameter");
  }
}

}  // namespace rockex::sim
