#include <grasp/core/plane.h>

#include <gtest/gtest.h>

namespace grasp {
namespace {

TEST(Plane, SignedDistanceAndFlip) {
  const Plane table{Eigen::Vector3d::UnitZ(), -0.1};  // z = 0.1
  EXPECT_DOUBLE_EQ(table.SignedDistance({5, -3, 0.1}), 0);
  EXPECT_DOUBLE_EQ(table.SignedDistance({0, 0, 0.35}), 0.25);
  EXPECT_DOUBLE_EQ(table.SignedDistance({0, 0, 0}), -0.1);
  const Plane f = table.Flipped();
  EXPECT_EQ(f.normal, -table.normal);
  EXPECT_DOUBLE_EQ(f.SignedDistance({0, 0, 0.35}), -0.25);
  const Plane dflt;
  EXPECT_EQ(dflt.normal, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(dflt.offset_m, 0);
}

}  // namespace
}  // namespace grasp
