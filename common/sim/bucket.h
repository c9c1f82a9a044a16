// The excavator bucket's shape: a few convex plates in the bucket frame, the
// interior used to decide "rock in bucket", and the capture point.
#pragma once

#include <vector>

#include "sim/polygon.h"

namespace rockex::sim {

// Bucket frame: origin at the capture point "bucket_ref" (where a captured
// rock sits; the pose the arm is commanded in), x_b toward the cutting edge,
// z_b up. With theta_b = 0 the floor is horizontal and the mouth faces +x
// (forward, the digging direction); theta_b > 0 curls the cutting edge up
// (the scoop). The default bucket (DefaultBucket), metres, bucket frame:
//
//                 D (-0.100, 0.115)  top of the back plate
//                 |  .
//   back plate    |    .        mouth (opening) D-E: 0.306 m
//                 |      .
//                 C (-0.085, -0.005) back/heel joint        origin (0,0)
//                  \                                      = capture point
//   heel chamfer    A (-0.050, -0.040) ---- floor ---- B (0.110, -0.040)
//                                                  cutting edge ---- E (0.160, -0.046)
//
// The inner surfaces run D-C-A-B-E; every plate is 0.012 m thick, offset
// outward from those surfaces (twice the largest default grain radius, so
// grains cannot pass through a plate between two 1/240 s substeps); the
// cutting edge is a wedge from 0.012 m at B to 0.006 m at the tip E. Small
// filler triangles close the outer corners. The interior is the convex hull
// of D, C, A, E. Capture point to cutting-edge tip: 0.160 m forward,
// 0.046 m down; to the floor: 0.040 m.
struct BucketGeometry {
  std::vector<Polygon2> plates_m;   // convex, counter-clockwise, <= 8 vertices each
  Polygon2 interior_m;              // convex, counter-clockwise; contains the origin
  Point2 cutting_edge_tip_m{};      // E
  Point2 back_top_m{};              // D
  double plate_thickness_m = 0.0;
  double opening_m = 0.0;           // |E - D|
};

// The bucket drawn above.
BucketGeometry DefaultBucket();

// Throws std::invalid_argument unless every plate is a convex
// counter-clockwise polygon with 3..8 vertices and positive area, and the
// interior is convex and contains the capture point.
void ValidateBucket(const BucketGeometry& bucket);

}  // namespace rockex::sim
