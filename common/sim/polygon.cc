// Planar polygon helpers.
#include "sim/polygon.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace rockex::sim {
namespace {
double Cross(const Point2& o, const Point2& a, const Point2& b) {
  return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0]);
}
}  // namespace

double PolygonDiameter(const Polygon2& v) {
  double best = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = i + 1; j < v.size(); ++j) {
      best = std::max(best, std::hypot(v[i][0] - v[j][0], v[i][1] - v[j][1]));
    }
  }
  return best;
}

double PolygonArea(const Polygon2& v) {
  double twice = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Point2& a = v[i];
    const Point2& b = v[(i + 1) % v.size()];
    twice += a[0] * b[1] - b[0] * a[1];
  }
  return 0.5 * twice;
}

Point2 PolygonCentroid(const Polygon2& v) {
  const double area = PolygonArea(v);
  if (v.size() < 3 || std::abs(area) < 1e-15) {
    throw std::invalid_argument("PolygonCentroid: polygon has zero area");
  }
  double cx = 0.0, cz = 0.0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Point2& a = v[i];
    const Point2& b = v[(i + 1) % v.size()];
    const double w = a[0] * b[1] - b[0] * a[1];
    cx += (a[0] + b[0]) * w;
    cz += (a[1] + b[1]) * w;
  }
  return {cx / (6.0 * area), cz / (6.0 * area)};
}

Polygon2 ConvexHull(Polygon2 p) {
  std::sort(p.begin(), p.end());
  p.erase(std::unique(p.begin(), p.end()), p.end());
  if (p.size() < 3) return p;
  Polygon2 hull(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p[i]) <= 0.0) --k;
    hull[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], p[i - 1]) <= 0.0) --k;
    hull[k++] = p[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

bool InsideConvex(const Polygon2& poly, const Point2& p, double margin_m) {
  if (poly.size() < 3) return false;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Point2& a = poly[i];
    const Point2& b = poly[(i + 1) % poly.size()];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
    if (len == 0.0) continue;
    if (Cross(a, b, p) / len < margin_m) return false;
  }
  return true;
}

Polygon2 TransformPolygon(const Pose2& pose, const Polygon2& polygon) {
  Polygon2 out;
  out.reserve(polygon.size());
  for (const Point2& q : polygon) out.push_back(ToWorld(pose, q));
  return out;
}

}  // namespace rockex::sim
