// Small planar polygon helpers (x-z plane, metres) used by rocks, the bucket
// and ground truth.
#pragma once

#include <vector>

#include "sim/pose2.h"

namespace rockex::sim {

using Polygon2 = std::vector<Point2>;

// Largest distance between two vertices (m). Empty input -> 0.
double PolygonDiameter(const Polygon2& vertices_m);

// Signed area (m^2, > 0 for counter-clockwise vertices).
double PolygonArea(const Polygon2& vertices_m);

// Area centroid. Throws std::invalid_argument for a zero-area polygon.
Point2 PolygonCentroid(const Polygon2& vertices_m);

// Convex hull, counter-clockwise, without collinear points (Andrew's
// monotone chain).
Polygon2 ConvexHull(Polygon2 points);

// True when `p` is at least `margin_m` inside every edge of the convex
// counter-clockwise polygon (margin 0: inside or on the boundary; a negative
// margin grows the polygon by |margin_m|).
bool InsideConvex(const Polygon2& polygon, const Point2& p, double margin_m = 0.0);

// `polygon` (given in the frame of `pose`) in world coordinates.
Polygon2 TransformPolygon(const Pose2& pose, const Polygon2& polygon);

}  // namespace rockex::sim
