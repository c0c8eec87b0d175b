#include "polygmap/mapping/polygon_ops.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

using namespace polygmap;
using namespace polygmap::mapping;

namespace {
Ring2 rect(double x0, double y0, double x1, double y1) { return {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}; }
Polygon3 poly(const Ring2& r, double z) {
  Polygon3 p;
  for (const auto& v : r) p.vertices.emplace_back(v.x(), v.y(), z);
  p.offset = z;
  return p;
}
}  // namespace

TEST(PolygonOps, IntersectionAreaAndCentroid) {
  const Overlap o = intersectXY(rect(0, 0, 1, 1), rect(0.5, 0.25, 2, 2));
  EXPECT_NEAR(o.area, 0.5 * 0.75, 1e-9);
  EXPECT_NEAR(o.centroid.x(), 0.75, 1e-9);
  EXPECT_NEAR(o.centroid.y(), 0.625, 1e-9);
  EXPECT_EQ(intersectXY(rect(0, 0, 1, 1), rect(2, 2, 3, 3)).area, 0.0);
  // Clockwise input is handled like counter-clockwise.
  Ring2 cw = rect(0.5, 0.25, 2, 2);
  std::reverse(cw.begin(), cw.end());
  EXPECT_NEAR(intersectXY(rect(0, 0, 1, 1), cw).area, 0.375, 1e-9);
}

TEST(PolygonOps, UnionKeepsAnLShape) {
  const Ring2 a = rect(0, 0, 1, 0.4), b = rect(0, 0, 0.4, 1);
  const Ring2 u = unionXY({&a, &b}, 0.0);
  EXPECT_EQ(u.size(), 6u);  // an L has 6 corners
  EXPECT_NEAR(signedArea(u), 0.4 + 0.4 - 0.16, 1e-9);
  // The convex hull fills the notch.
  std::vector<Eigen::Vector2d> pts(a.begin(), a.end());
  pts.insert(pts.end(), b.begin(), b.end());
  const Ring2 h = convexHull(pts);
  EXPECT_EQ(h.size(), 5u);
  EXPECT_NEAR(signedArea(h), 1.0 - 0.5 * 0.6 * 0.6, 1e-9);
}

TEST(PolygonOps, UnionCleansNearlyCollinearVertices) {
  // Two copies of a square shifted by 1 mm: the union has tiny steps, cleaned away at 3 mm.
  const Ring2 a = rect(0, 0, 1, 1), b = rect(0.001, 0.001, 1.001, 1.001);
  const Ring2 raw = unionXY({&a, &b}, 0.0);
  const Ring2 clean = unionXY({&a, &b}, 0.003);
  EXPECT_GT(raw.size(), 4u);
  EXPECT_LE(clean.size(), 6u);
  EXPECT_NEAR(signedArea(clean), 1.0, 0.005);
}

TEST(PolygonOps, IoU) {
  EXPECT_NEAR(iouXY(rect(0, 0, 1, 1), rect(0, 0, 1, 1)), 1.0, 1e-9);
  EXPECT_NEAR(iouXY(rect(0, 0, 1, 1), rect(0.5, 0, 1.5, 1)), 0.5 / 1.5, 1e-9);
  EXPECT_EQ(iouXY(rect(0, 0, 1, 1), rect(3, 3, 4, 4)), 0.0);
}

TEST(PolygonOps, SimpleRings) {
  EXPECT_TRUE(isSimpleRing(rect(0, 0, 1, 1)));
  EXPECT_FALSE(isSimpleRing({{0, 0}, {1, 1}, {1, 0}, {0, 1}}));  // bow tie
  EXPECT_FALSE(isSimpleRing({{0, 0}, {2, 0}, {1, 0}, {1, 1}}));  // folds back on itself
  // Touching itself at a vertex (figure eight through one point).
  EXPECT_FALSE(isSimpleRing({{0, 0}, {1, 0}, {1, 1}, {2, 1}, {2, 2}, {1, 2}, {1, 1}, {0, 1}}));
  // A repeated vertex is harmless.
  EXPECT_TRUE(isSimpleRing({{0, 0}, {1, 0}, {1, 0}, {1, 1}, {0, 1}}));
}

TEST(PolygonOps, CheckPolygonNamesEachDefect) {
  const double tilt = 20 * M_PI / 180;
  EXPECT_EQ(checkPolygon(poly(rect(0, 0, 1, 1), 0.1), tilt), PolygonDefect::None);
  EXPECT_EQ(checkPolygon(poly({{0, 0}, {1, 0}}, 0.1), tilt), PolygonDefect::TooFewVertices);
  Polygon3 nan = poly(rect(0, 0, 1, 1), 0.1);
  nan.vertices[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(checkPolygon(nan, tilt), PolygonDefect::NonFinite);
  EXPECT_EQ(checkPolygon(poly({{0, 0}, {1, 1}, {2, 2}, {3, 3}}, 0.1), tilt), PolygonDefect::Collinear);
  EXPECT_EQ(checkPolygon(poly({{0, 0}, {1, 1}, {1, 0}, {0, 1}}, 0.1), tilt), PolygonDefect::SelfIntersecting);
  Polygon3 steep = poly(rect(0, 0, 1, 1), 0.1);
  steep.normal = Eigen::Vector3d(std::sin(0.6), 0, std::cos(0.6));  // 34 deg
  EXPECT_EQ(checkPolygon(steep, tilt), PolygonDefect::TooSteep);
}

TEST(PolygonOps, OffsetShrinksAndGrows) {
  EXPECT_NEAR(signedArea(offsetXY(rect(0, 0, 1, 0.5), -0.1)), 0.8 * 0.3, 1e-6);
  EXPECT_NEAR(signedArea(offsetXY(rect(0, 0, 1, 0.5), 0.1)), 1.2 * 0.7, 1e-6);  // mitred corners
  EXPECT_TRUE(offsetXY(rect(0, 0, 1, 0.1), -0.06).empty());
}
