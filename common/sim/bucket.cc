// The default bucket's plates, built from its inner surface.
#include "sim/bucket.h"

#include <cmath>
#include <stdexcept>

namespace rockex::sim {
namespace {

Point2 Add(const Point2& a, const Point2& b, double s = 1.0) { return {a[0] + s * b[0], a[1] + s * b[1]}; }

// Outward unit normal of the inner-surface segment p -> q (the interior is on
// the left of the chain, so outward is the right-hand normal).
Point2 Outward(const Point2& p, const Point2& q) {
  const double dx = q[0] - p[0], dz = q[1] - p[1];
  const double len = std::hypot(dx, dz);
  return {dz / len, -dx / len};
}

}  // namespace

BucketGeometry DefaultBucket() {
  constexpr double kThickness_m = 0.012;
  const Point2 d{-0.100, 0.115}, c{-0.085, -0.005}, a{-0.050, -0.040}, b{0.110, -0.040}, e{0.160, -0.046};
  const Polygon2 chain{d, c, a, b};

  BucketGeometry g;
  g.plate_thickness_m = kThickness_m;
  for (std::size_t i = 0; i + 1 < chain.size(); ++i) {
    const Point2 n = Outward(chain[i], chain[i + 1]);
    g.plates_m.push_back(ConvexHull({chain[i], chain[i + 1], Add(chain[i + 1], n, kThickness_m),
                                     Add(chain[i], n, kThickness_m)}));
  }
  // Corner fillers between consecutive plates (outer side).
  for (std::size_t i = 1; i + 1 < chain.size(); ++i) {
    const Point2 n0 = Outward(chain[i - 1], chain[i]);
    const Point2 n1 = Outward(chain[i], chain[i + 1]);
    g.plates_m.push_back(ConvexHull({chain[i], Add(chain[i], n0, kThickness_m), Add(chain[i], n1, kThickness_m)}));
  }
  // Cutting edge: a wedge from the floor's front to the tip.
  const double bottom_z = b[1] - kThickness_m;
  g.plates_m.push_back(ConvexHull({b, e, {e[0], bottom_z}, {b[0], bottom_z}}));

  g.interior_m = ConvexHull({d, c, a, e});
  g.cutting_edge_tip_m = e;
  g.back_top_m = d;
  g.opening_m = std::hypot(e[0] - d[0], e[1] - d[1]);
  return g;
}

void ValidateBucket(const BucketGeometry& bucket) {
  if (bucket.plates_m.empty()) throw std::invalid_argument("bucket: needs at least one plate");
  for (const Polygon2& p : bucket.plates_m) {
    if (p.size() < 3 || p.size() > 8 || ConvexHull(p).size() != p.size() || PolygonArea(p) <= 1e-8) {
      throw std::invalid_argument("bucket: every plate must be convex, counter-clockwise, 3..8 vertices");
    }
  }
  const Polygon2& in = bucket.interior_m;
  if (in.size() < 3 || ConvexHull(in).size() != in.size() || PolygonArea(in) <= 0.0 ||
      !InsideConvex(in, {0.0, 0.0})) {
    throw std::invalid_argument("bucket: interior must be convex and contain the capture point");
  }
}

}  // namespace rockex::sim
