// Plane geometry (sim/src/geometry.hpp) against shapes whose answers are known
// by hand: areas, convexity, distances, overlaps, ray entries and widths.
#include "geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

namespace endoswarm::sim {
namespace {

// The square [0, 2] x [0, 2], counter-clockwise.
const std::vector<Vec2> square_2m = {{0, 0}, {2, 0}, {2, 2}, {0, 2}};

Shape polygon_shape(std::vector<Vec2> vertices) {
  Shape s;
  s.vertices = std::move(vertices);
  return s;
}
Shape circle_shape(Vec2 center, double radius_m) {
  Shape s;
  s.kind = Shape::Kind::circle;
  s.center = center;
  s.radius_m = radius_m;
  return s;
}

TEST(Geometry, VectorArithmetic) {
  EXPECT_EQ(dot({1, 2}, {3, -4}), -5.0);
  EXPECT_EQ(cross({1, 0}, {0, 1}), 1.0);  // positive: b is counter-clockwise of a
  EXPECT_EQ(cross({0, 1}, {1, 0}), -1.0);
  EXPECT_EQ(length({3, 4}), 5.0);
  const Vec2 v = Vec2{1, 2} - 2.0 * Vec2{3, -1} + Vec2{0.5, 0};
  EXPECT_EQ(v.x, -4.5);
  EXPECT_EQ(v.y, 4.0);
}

TEST(Geometry, SignedAreaIsPositiveCounterClockwise) {
  EXPECT_EQ(signed_area(square_2m), 4.0);
  EXPECT_EQ(signed_area({{0, 0}, {0, 2}, {2, 2}, {2, 0}}), -4.0);
  EXPECT_EQ(signed_area({{0, 0}, {3, 0}, {0, 1}}), 1.5);
}

TEST(Geometry, StrictConvexityRejectsStraightConcaveAndStarPolygons) {
  EXPECT_TRUE(is_strictly_convex(square_2m));
  EXPECT_TRUE(is_strictly_convex({{0, 0}, {0, 2}, {2, 2}, {2, 0}}));  // clockwise: turns agree
  EXPECT_FALSE(is_strictly_convex({{0, 0}, {2, 0}}));
  EXPECT_FALSE(is_strictly_convex({{0, 0}, {1, 0}, {2, 0}, {2, 2}, {0, 2}}));  // straight at (1, 0)
  EXPECT_FALSE(is_strictly_convex({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}}));  // dent
  // A pentagram: every turn is to the left, but it winds twice.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) {
    const double a = 2 * std::numbers::pi * (2 * k) / 5;
    star.push_back({std::cos(a), std::sin(a)});
  }
  EXPECT_FALSE(is_strictly_convex(star));
}

TEST(Geometry, RectangleCornersCounterClockwiseAndRotated) {
  const auto r = rectangle({1, 1}, 4, 2);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].x, -1.0);
  EXPECT_EQ(r[0].y, 0.0);
  EXPECT_EQ(r[2].x, 3.0);
  EXPECT_EQ(r[2].y, 2.0);
  EXPECT_EQ(signed_area(r), 8.0);
  const auto turned = rectangle({0, 0}, 4, 2, std::numbers::pi / 2);  // now 2 wide, 4 high
  EXPECT_NEAR(turned[0].x, 1.0, 1e-12);
  EXPECT_NEAR(turned[0].y, -2.0, 1e-12);
  EXPECT_NEAR(signed_area(turned), 8.0, 1e-12);
}

TEST(Geometry, DistanceToSegmentFromItsInsideEndsAndAPoint) {
  EXPECT_EQ(distance_to_segment({1, 3}, {0, 0}, {2, 0}), 3.0);   // foot inside
  EXPECT_EQ(distance_to_segment({5, 4}, {0, 0}, {2, 0}), 5.0);   // beyond b: to b
  EXPECT_EQ(distance_to_segment({-3, -4}, {0, 0}, {2, 0}), 5.0);  // before a: to a
  EXPECT_EQ(distance_to_segment({3, 4}, {0, 0}, {0, 0}), 5.0);   // a point
}

TEST(Geometry, InsideConvexIncludesTheBoundary) {
  EXPECT_TRUE(inside_convex({1, 1}, square_2m));
  EXPECT_TRUE(inside_convex({2, 1}, square_2m));
  EXPECT_TRUE(inside_convex({0, 0}, square_2m));
  EXPECT_FALSE(inside_convex({2.001, 1}, square_2m));
  EXPECT_FALSE(inside_convex({1, -0.001}, square_2m));
}

TEST(Geometry, DistanceToShapeIsZeroInsideAndToTheNearestEdgeOutside) {
  const Shape sq = polygon_shape(square_2m);
  EXPECT_EQ(distance_to_shape({1, 1}, sq), 0.0);
  EXPECT_EQ(distance_to_shape({1, 5}, sq), 3.0);   // above the top edge
  EXPECT_EQ(distance_to_shape({5, 6}, sq), 5.0);   // beyond the corner (2, 2)
  const Shape c = circle_shape({10, 0}, 1);
  EXPECT_EQ(distance_to_shape({10, 0.5}, c), 0.0);
  EXPECT_EQ(distance_to_shape({13, 4}, c), 4.0);
}

TEST(Geometry, PolygonsOverlapBySeparatingAxes) {
  EXPECT_TRUE(polygons_overlap(square_2m, rectangle({2.5, 1}, 2, 1)));
  EXPECT_TRUE(polygons_overlap(square_2m, rectangle({3, 1}, 2, 1)));  // touching at x = 2
  EXPECT_FALSE(polygons_overlap(square_2m, rectangle({3.01, 1}, 2, 1)));
  // A diamond off the square's corner: their bounds overlap, only the
  // diamond's diagonal edge separates them.
  const std::vector<Vec2> diamond = {{2.9, 2.0}, {3.5, 2.6}, {2.9, 3.2}, {2.3, 2.6}};
  EXPECT_FALSE(polygons_overlap(square_2m, diamond));
  EXPECT_FALSE(polygons_overlap(diamond, square_2m));
}

TEST(Geometry, ShapesOverlapWithinTheMargin) {
  const Shape sq = polygon_shape(square_2m);
  const Shape c = circle_shape({4, 1}, 1);  // 1 m from the square's east edge
  EXPECT_FALSE(shapes_overlap(sq, c));
  EXPECT_FALSE(shapes_overlap(c, sq, 0.99));
  EXPECT_TRUE(shapes_overlap(sq, c, 1.01));
  EXPECT_TRUE(shapes_overlap(circle_shape({0, 0}, 1), circle_shape({1.5, 0}, 0.6)));
  EXPECT_FALSE(shapes_overlap(circle_shape({0, 0}, 1), circle_shape({1.5, 0}, 0.4), 0.09));
  EXPECT_TRUE(shapes_overlap(circle_shape({0, 0}, 1), circle_shape({1.5, 0}, 0.4), 0.11));
  // Two squares 0.5 m apart: a polygon margin is measured from the vertices.
  const Shape east = polygon_shape(rectangle({3.5, 1}, 2, 2));
  EXPECT_FALSE(shapes_overlap(sq, east, 0.49));
  EXPECT_TRUE(shapes_overlap(sq, east, 0.51));
}

TEST(Geometry, ClipSegmentGivesThePartInsideAPolygon) {
  const Clip through = clip_segment({-1, 1}, {3, 1}, square_2m);  // x from -1 to 3
  EXPECT_EQ(through.enter, 0.25);
  EXPECT_EQ(through.exit, 0.75);
  EXPECT_TRUE(through.entered);
  const Clip from_inside = clip_segment({1, 1}, {5, 1}, square_2m);
  EXPECT_EQ(from_inside.enter, 0.0);
  EXPECT_EQ(from_inside.exit, 0.25);
  EXPECT_FALSE(from_inside.entered);
  EXPECT_TRUE(clip_segment({-1, 3}, {3, 3}, square_2m).empty());  // parallel, above
  EXPECT_TRUE(clip_segment({-1, 1}, {-0.5, 1}, square_2m).empty());  // stops short
}

TEST(Geometry, RayEntryIntoPolygonsAndCircles) {
  EXPECT_EQ(ray_entry({-2, 1}, {2, 1}, polygon_shape(square_2m)), 0.5);
  EXPECT_EQ(ray_entry({1, 1}, {5, 1}, polygon_shape(square_2m)), -1.0);   // starts inside
  EXPECT_EQ(ray_entry({-2, 1}, {-1, 1}, polygon_shape(square_2m)), -1.0);  // too short
  const Shape c = circle_shape({5, 0}, 1);
  EXPECT_EQ(ray_entry({0, 0}, {10, 0}, c), 0.4);   // enters at x = 4, not 6
  EXPECT_EQ(ray_entry({10, 0}, {0, 0}, c), 0.4);   // from the other side, at x = 6
  EXPECT_EQ(ray_entry({5, 0}, {10, 0}, c), -1.0);  // starts inside
  EXPECT_EQ(ray_entry({4, 0}, {10, 0}, c), 0.0);   // on the circle, heading in
  EXPECT_EQ(ray_entry({0, 2}, {10, 2}, c), -1.0);  // passes above
  EXPECT_EQ(ray_entry({0, 0}, {3, 0}, c), -1.0);   // stops short
}

TEST(Geometry, BoundsAndMinimumWidth) {
  const auto [lo, hi] = bounds(polygon_shape({{1, -1}, {4, 0}, {2, 3}}));
  EXPECT_EQ(lo.x, 1.0);
  EXPECT_EQ(lo.y, -1.0);
  EXPECT_EQ(hi.x, 4.0);
  EXPECT_EQ(hi.y, 3.0);
  const auto [clo, chi] = bounds(circle_shape({1, 2}, 0.5));
  EXPECT_EQ(clo.x, 0.5);
  EXPECT_EQ(chi.y, 2.5);
  EXPECT_EQ(min_width(circle_shape({0, 0}, 0.3)), 0.6);
  EXPECT_NEAR(min_width(polygon_shape(rectangle({0, 0}, 3, 1, 0.5))), 1.0, 1e-12);
  // A right triangle with legs 3 and 4: narrowest across its hypotenuse, 12 / 5.
  EXPECT_NEAR(min_width(polygon_shape({{0, 0}, {4, 0}, {0, 3}})), 2.4, 1e-12);
}

}  // namespace
}  // namespace endoswarm::sim
