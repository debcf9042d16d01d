#include <grasp/detect/polygon.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/math.h>

namespace grasp {
namespace {

GraspRect Rect(double x, double y, double th, double w, double h) { return {x, y, th, w, h}; }

// Turns both rectangles about the origin: IoU must not change.
double RotatedPairIoU(GraspRect a, GraspRect b, double phi) {
  auto turn = [phi](GraspRect r) {
    // Angles are counter-clockwise on screen (y down): a point turns by (x, y) -> (x c + y s, -x s + y c).
    const double c = std::cos(phi), s = std::sin(phi);
    GraspRect o = r;
    o.x = r.x * c + r.y * s;
    o.y = -r.x * s + r.y * c;
    o.theta = WrapAngle(r.theta + phi);
    return o;
  };
  return RectIoU(turn(a), turn(b));
}

TEST(RectIoU, Identical) { EXPECT_NEAR(RectIoU(Rect(5, 5, 0.7, 40, 20), Rect(5, 5, 0.7, 40, 20)), 1.0, 1e-12); }

TEST(RectIoU, AxisAlignedOffsetMatchesClosedForm) {
  // 40x20 rectangles offset by (dx, dy): overlap (40 - dx)(20 - dy).
  for (double dx : {0.0, 3.0, 17.5, 39.0})
    for (double dy : {0.0, 1.25, 11.0}) {
      const double inter = (40 - dx) * (20 - dy);
      const double expect = inter / (2 * 800 - inter);
      EXPECT_NEAR(RectIoU(Rect(0, 0, 0, 40, 20), Rect(dx, dy, 0, 40, 20)), expect, 1e-9) << dx << " " << dy;
      for (double phi : {0.3, 1.0, 2.2})
        EXPECT_NEAR(RotatedPairIoU(Rect(0, 0, 0, 40, 20), Rect(dx, dy, 0, 40, 20), phi), expect, 1e-9);
    }
}

TEST(RectIoU, SquareAndItsFortyFiveDegreeTurn) {
  // Intersection is a regular octagon of area (2 sqrt2 - 2) s^2; IoU = 1 / sqrt(2).
  EXPECT_NEAR(RectIoU(Rect(10, 10, 0, 30, 30), Rect(10, 10, kPi / 4, 30, 30)), 1 / std::sqrt(2.0), 1e-9);
}

TEST(RectIoU, QuarterTurnOfRectangle) {
  // w x h and its 90-degree turn about the centre: overlap h x h, union 2wh - h^2.
  const double w = 50, h = 20;
  EXPECT_NEAR(RectIoU(Rect(0, 0, 0.4, w, h), Rect(0, 0, 0.4 + kPi / 2, w, h)), h * h / (2 * w * h - h * h), 1e-9);
}

TEST(RectIoU, ContainedAndDisjoint) {
  EXPECT_NEAR(RectIoU(Rect(0, 0, 1.1, 40, 20), Rect(0, 0, 1.1, 20, 10)), 200.0 / 800.0, 1e-9);
  EXPECT_EQ(RectIoU(Rect(0, 0, 0.2, 10, 10), Rect(100, 0, 0.2, 10, 10)), 0.0);
  // Touching along an edge: zero overlap.
  EXPECT_NEAR(RectIoU(Rect(0, 0, 0, 10, 10), Rect(10, 0, 0, 10, 10)), 0.0, 1e-12);
}

TEST(RectIoU, CrossShapedOverlap) {
  // A 60x10 bar and a 10x60 bar crossing at their centres: overlap 100, union 1100.
  EXPECT_NEAR(RectIoU(Rect(0, 0, 0, 60, 10), Rect(0, 0, kPi / 2, 60, 10)), 100.0 / 1100.0, 1e-9);
}

TEST(ConvexIoU, OrientationDoesNotMatter) {
  Polygon a = {Vec2(0, 0), Vec2(4, 0), Vec2(4, 3), Vec2(0, 3)};
  Polygon b = {Vec2(2, 1), Vec2(2, 5), Vec2(6, 5), Vec2(6, 1)};  // clockwise in y-up terms
  // Overlap [2,4]x[1,3] = 4; union 12 + 16 - 4 = 24.
  EXPECT_NEAR(ConvexIoU(a, b), 4.0 / 24.0, 1e-12);
  EXPECT_NEAR(ConvexIoU(b, a), 4.0 / 24.0, 1e-12);
}

}  // namespace
}  // namespace grasp
