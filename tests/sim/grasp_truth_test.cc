// The exact-geometry judge on a hand-built scene whose grasp family is known: a 70 x 16 x 30 mm box along the
// table's x, grasped across its 16 mm along y anywhere on the middle 40 mm of its length.
#include <grasp/sim/grasp_truth.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/gripper.h>
#include <grasp/core/math.h>
#include "tests/synth_fixtures.h"

namespace grasp::sim {
namespace {

using Eigen::Vector3d;

constexpr double kWidth = 0.016, kHeight = 0.03, kGraspZ = 0.015;

SynthScene BoxScene() {
  SynthScene s = test::CameraAboveTable(0.5);
  SynthObject box = test::BoxOnTable(0.07, kWidth, kHeight, 0);
  GraspFamily f;
  f.type = GraspFamily::Type::kParallel;
  f.center_from_m = Vector3d(-0.02, 0, kGraspZ);
  f.center_to_m = Vector3d(0.02, 0, kGraspZ);
  f.closing_axis = Vector3d::UnitY();
  f.width_m = kWidth;
  f.opening_m = kWidth + 0.008;
  f.grasp_height_m = kGraspZ;
  f.top_height_m = kHeight;
  box.families.push_back(f);
  s.objects.push_back(box);
  return s;
}

TableGrasp Across(double x, double y, double yaw_from_y_rad, double opening_m) {
  TableGrasp g;
  g.center = Vector3d(x, y, kGraspZ);
  g.axis = Vector3d(-std::sin(yaw_from_y_rad), std::cos(yaw_from_y_rad), 0);
  g.opening_m = opening_m;
  return g;
}

TEST(NearestFamily, MeasuresCentreAngleAndWidthAgainstTheFamily) {
  const SynthScene s = BoxScene();
  const auto e = NearestFamily(s, Across(0.005, 0.003, 10 * kDeg, 0.03));
  ASSERT_TRUE(e);
  EXPECT_EQ(e->object, 0);
  EXPECT_EQ(e->family, 0);
  EXPECT_NEAR(e->center_m, 0.003, 1e-9);  // within the segment: only the offset across it counts
  EXPECT_NEAR(e->angle_rad, 10 * kDeg, 1e-9);
  EXPECT_NEAR(e->width_m, 0.03 - kWidth, 1e-9);
}

TEST(NearestFamily, BeyondTheSegmentTheDistanceIsToItsEnd) {
  const auto e = NearestFamily(BoxScene(), Across(0.03, 0, 0, kWidth));
  ASSERT_TRUE(e);
  EXPECT_NEAR(e->center_m, 0.01, 1e-9);
  EXPECT_NEAR(e->angle_rad, 0, 1e-9);
  EXPECT_NEAR(e->width_m, 0, 1e-9);
}

TEST(NearestFamily, TheClosingAxisSignDoesNotMatter) {
  const auto a = NearestFamily(BoxScene(), Across(0, 0, 20 * kDeg, 0.02));
  const auto b = NearestFamily(BoxScene(), Across(0, 0, 20 * kDeg + kPi, 0.02));
  ASSERT_TRUE(a && b);
  EXPECT_NEAR(a->angle_rad, b->angle_rad, 1e-9);
}

TEST(NearestFamily, NoneWithoutAGraspableObject) {
  SynthScene s = test::CameraAboveTable(0.5);
  s.objects.push_back(test::BoxOnTable(0.07, kWidth, kHeight, 0));  // no family
  EXPECT_FALSE(NearestFamily(s, Across(0, 0, 0, 0.02)));
}

TEST(ExactForceClosure, AcrossTheBoxIsInForceClosureWithItsTrueWidth) {
  const GripperModel gripper;
  const ExactClosure c = ExactForceClosure(BoxScene(), Across(0.01, 0.002, 0, kWidth), gripper, 0.5);
  EXPECT_TRUE(c.force_closure) << c.why;
  EXPECT_NEAR(c.width_m, kWidth, 1e-6);
  EXPECT_NEAR(c.angle1_rad, 0, 1e-6);
  EXPECT_NEAR(c.angle2_rad, 0, 1e-6);
}

TEST(ExactForceClosure, TheFrictionConeDecides) {
  const GripperModel gripper;
  const SynthScene s = BoxScene();
  // The faces' normals are along y: an axis 20 degrees off is inside a cone of atan(0.5) = 26.6 degrees, 35 is not.
  const ExactClosure in = ExactForceClosure(s, Across(0, 0, 20 * kDeg, kWidth), gripper, 0.5);
  EXPECT_TRUE(in.force_closure) << in.why;
  EXPECT_NEAR(in.angle1_rad, 20 * kDeg, 1e-6);
  EXPECT_NEAR(in.width_m, kWidth / std::cos(20 * kDeg), 1e-6);
  const ExactClosure out = ExactForceClosure(s, Across(0, 0, 35 * kDeg, kWidth), gripper, 0.5);
  EXPECT_FALSE(out.force_closure);
  EXPECT_FALSE(out.why.empty());
  // With more friction the same contacts pass the cone test (what fails then, if anything, is not the cone).
  const ExactClosure more = ExactForceClosure(s, Across(0, 0, 35 * kDeg, kWidth), gripper, 1.0);
  EXPECT_NE(more.why, out.why) << more.why;
  EXPECT_NEAR(more.angle1_rad, 35 * kDeg, 1e-6);
}

TEST(ExactForceClosure, NothingBetweenTheJawsOrTooWideIsNot) {
  const GripperModel gripper;
  const SynthScene s = BoxScene();
  const ExactClosure empty = ExactForceClosure(s, Across(0.2, 0.2, 0, 0.02), gripper, 0.5);
  EXPECT_FALSE(empty.force_closure);
  EXPECT_FALSE(empty.why.empty());
  // Along the box's 70 mm length: wider than the gripper opens.
  const ExactClosure along = ExactForceClosure(s, Across(0, 0, 90 * kDeg, 0.02), gripper, 0.5);
  EXPECT_FALSE(along.force_closure);
}

}  // namespace
}  // namespace grasp::sim
