// Polygon helpers: area, centroid, diameter, hull, containment.
#include "sim/polygon.h"

#include <gtest/gtest.h>

namespace rockex::sim {
namespace {

const Polygon2 kSquare{{0.0, 0.0}, {2.0, 0.0}, {2.0, 1.0}, {0.0, 1.0}};  // 2 x 1 rectangle

TEST(Polygon, AreaCentroidDiameterOfRectangle) {
  EXPECT_NEAR(PolygonArea(kSquare), 2.0, 1e-12);
  const Point2 c = PolygonCentroid(kSquare);
  EXPECT_NEAR(c[0], 1.0, 1e-12);
  EXPECT_NEAR(c[1], 0.5, 1e-12);
  EXPECT_NEAR(PolygonDiameter(kSquare), std::sqrt(5.0), 1e-12);
}

TEST(Polygon, HullDropsInteriorAndCollinearPointsAndIsCounterClockwise) {
  const Polygon2 hull = ConvexHull({{2.0, 1.0}, {0.0, 0.0}, {1.0, 0.5}, {1.0, 0.0}, {2.0, 0.0}, {0.0, 1.0}});
  EXPECT_EQ(hull.size(), 4u);
  EXPECT_GT(PolygonArea(hull), 0.0);
}

TEST(Polygon, InsideConvexWithMargins) {
  EXPECT_TRUE(InsideConvex(kSquare, {1.0, 0.5}));
  EXPECT_TRUE(InsideConvex(kSquare, {1.0, 0.5}, 0.49));
  EXPECT_FALSE(InsideConvex(kSquare, {1.0, 0.5}, 0.51));
  EXPECT_FALSE(InsideConvex(kSquare, {2.1, 0.5}));
  EXPECT_TRUE(InsideConvex(kSquare, {2.1, 0.5}, -0.11));  // grown by 0.11
}

TEST(Polygon, TransformRotatesAboutThePoseOrigin) {
  const Polygon2 p = TransformPolygon(Pose2{1.0, 2.0, M_PI / 2}, {{1.0, 0.0}});
  EXPECT_NEAR(p[0][0], 1.0, 1e-12);
  EXPECT_NEAR(p[0][1], 3.0, 1e-12);
}

TEST(Polygon, CentroidOfDegeneratePolygonThrows) {
  EXPECT_THROW(PolygonCentroid({{0.0, 0.0}, {1.0, 0.0}}), std::invalid_argument);
}

}  // namespace
}  // namespace rockex::sim
