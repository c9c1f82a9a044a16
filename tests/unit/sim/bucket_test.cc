// The default bucket: documented geometry, valid plates, capture point inside.
#include "sim/bucket.h"

#include <gtest/gtest.h>

namespace rockex::sim {
namespace {

TEST(Bucket, DefaultGeometryMatchesTheHeader) {
  const BucketGeometry b = DefaultBucket();
  EXPECT_NEAR(b.opening_m, std::hypot(0.26, 0.161), 1e-12);  // 0.306 m
  EXPECT_NEAR(b.plate_thickness_m, 0.012, 1e-15);
  EXPECT_NEAR(b.cutting_edge_tip_m[0], 0.160, 1e-15);
  EXPECT_NEAR(b.cutting_edge_tip_m[1], -0.046, 1e-15);
  EXPECT_NO_THROW(ValidateBucket(b));
  EXPECT_EQ(b.plates_m.size(), 6u);  // back, heel, floor, two corner fillers, cutting edge
}

TEST(Bucket, OpeningFitsPaperRockRatio) {
  // Paper: rocks are 30-80 % of the bucket; train_large (0.18 m) is 59 %.
  const double opening = DefaultBucket().opening_m;
  EXPECT_GT(0.18 / opening, 0.3);
  EXPECT_LT(0.18 / opening, 0.8);
}

TEST(Bucket, CapturePointIsInsideAndPlatesAreOutsideTheInterior) {
  const BucketGeometry b = DefaultBucket();
  EXPECT_TRUE(InsideConvex(b.interior_m, {0.0, 0.0}, 0.03));
  for (const Polygon2& plate : b.plates_m) {
    const Point2 c = PolygonCentroid(plate);
    EXPECT_FALSE(InsideConvex(b.interior_m, c, 0.001));
  }
}

TEST(Bucket, InvalidPlateThrows) {
  BucketGeometry b = DefaultBucket();
  b.plates_m.push_back({{0.0, 0.0}, {1.0, 0.0}});
  EXPECT_THROW(ValidateBucket(b), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::sim
