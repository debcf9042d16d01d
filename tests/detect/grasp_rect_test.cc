#include <grasp/detect/grasp_rect.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/math.h>

namespace grasp {
namespace {

TEST(GraspRect, AngleIsCounterClockwiseOnScreen) {
  // Closing direction pointing right and up on screen (dx > 0, dy < 0 with y down) is +45 degrees.
  GraspRect r{100, 100, kPi / 4, 20, 10};
  const Vec2 u = r.ClosingAxis();
  EXPECT_NEAR(u.x(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(u.y(), -std::sqrt(0.5), 1e-12);
  const Corners c = ToCorners(r);
  const Vec2 d = c[1] - c[0];
  EXPECT_NEAR(std::atan2(-d.y(), d.x()), kPi / 4, 1e-12);
  EXPECT_NEAR(d.norm(), 20, 1e-12);              // first edge: opening w
  EXPECT_NEAR((c[2] - c[1]).norm(), 10, 1e-12);  // second edge: plate h
}

TEST(GraspRect, CornersRoundTrip) {
  for (double th : {0.0, 0.3, 1.2, kPi / 2, 2.9}) {
    GraspRect r{320.5, 240.25, th, 57, 21};
    GraspRect b = FromCorners(ToCorners(r));
    EXPECT_NEAR(b.x, r.x, 1e-9);
    EXPECT_NEAR(b.y, r.y, 1e-9);
    EXPECT_NEAR(b.theta, r.theta, 1e-12);
    EXPECT_NEAR(b.w, r.w, 1e-9);
    EXPECT_NEAR(b.h, r.h, 1e-9);
  }
}

TEST(GraspRect, FromCornersOfCornellRow) {
  // First rectangle of Cornell's pcd0100cpos.txt.
  Corners c = {Vec2(253, 319.7), Vec2(309, 324), Vec2(307, 350), Vec2(251, 345.7)};
  GraspRect r = FromCorners(c);
  EXPECT_NEAR(r.x, 280.0, 1e-9);
  EXPECT_NEAR(r.y, 334.85, 1e-9);
  EXPECT_NEAR(r.w, std::hypot(56, 4.3), 1e-9);
  EXPECT_NEAR(r.h, std::hypot(2, 26), 1e-9);
  EXPECT_NEAR(r.theta, WrapAngle(std::atan2(-4.3, 56)), 1e-12);  // slightly clockwise: just under 180 degrees
  EXPECT_GT(r.theta, kPi * 0.9);
}

TEST(GraspRect, WrapAndDiff) {
  EXPECT_NEAR(WrapAngle(-0.1), kPi - 0.1, 1e-12);
  EXPECT_NEAR(WrapAngle(kPi + 0.2), 0.2, 1e-12);
  EXPECT_GE(WrapAngle(-1e-18), 0.0);
  EXPECT_LT(WrapAngle(-1e-18), kPi);
  EXPECT_NEAR(AngleDiffModPi(0.05, kPi - 0.05), 0.1, 1e-12);
  EXPECT_NEAR(AngleDiffModPi(0.0, kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(AngleDiffModPi(3 * kPi + 0.1, 0.0), 0.1, 1e-9);
}

}  // namespace
}  // namespace grasp
