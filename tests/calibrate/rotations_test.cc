#include <grasp/calibrate/rotations.h>

#include <gtest/gtest.h>

namespace grasp::calibrate {
namespace {

Eigen::Matrix3d Rot(double deg, const Eigen::Vector3d& axis) {
  return Eigen::AngleAxisd(deg / kDegPerRad, axis.normalized()).toRotationMatrix();
}

TEST(Rotations, NearestRotationProjectsOntoSO3) {
  const Eigen::Matrix3d r = Rot(30, Eigen::Vector3d(1, 2, 3));
  // A rotation is its own nearest rotation.
  EXPECT_LT((NearestRotation(r) - r).norm(), 1e-12);
  // A scaled, slightly skewed rotation comes back orthonormal with determinant +1, close to the rotation.
  Eigen::Matrix3d m = 2.5 * r;
  m(0, 1) += 0.01;
  const Eigen::Matrix3d n = NearestRotation(m);
  EXPECT_LT((n.transpose() * n - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  EXPECT_NEAR(n.determinant(), 1.0, 1e-12);
  EXPECT_LT((n - r).norm(), 0.01);
  // A reflection is turned into a rotation, not kept.
  EXPECT_NEAR(NearestRotation(-Eigen::Matrix3d::Identity()).determinant(), 1.0, 1e-12);
}

TEST(Rotations, RobustMeanIgnoresAFlippedRotation) {
  const Eigen::Matrix3d r = Rot(40, Eigen::Vector3d(0, 0, 1));
  std::vector<Eigen::Matrix3d> rs = {r * Rot(1, Eigen::Vector3d::UnitX()), r * Rot(-1, Eigen::Vector3d::UnitX()),
                                     r * Rot(1, Eigen::Vector3d::UnitY()), r * Rot(-1, Eigen::Vector3d::UnitY()),
                                     r * Rot(170, Eigen::Vector3d::UnitX())};  // a PnP flip
  const auto mean = RobustRotationMean(rs);
  ASSERT_TRUE(mean);
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  a.linear() = *mean;
  b.linear() = r;
  EXPECT_LT(RotationErrorDeg(a, b), 0.01);
  // With every rotation accepted (180 degrees) the flip pulls the mean away.
  a.linear() = *RobustRotationMean(rs, 180);
  EXPECT_GT(RotationErrorDeg(a, b), 1.0);
  EXPECT_FALSE(RobustRotationMean({}));
}

TEST(Rotations, ErrorsBetweenTransforms) {
  Eigen::Isometry3d a = Eigen::Isometry3d::Identity(), b = Eigen::Isometry3d::Identity();
  a.translation() = Eigen::Vector3d(0.1, 0.2, 0.3);
  b.translation() = Eigen::Vector3d(0.1, 0.2, 0.303);
  b.linear() = Rot(2.5, Eigen::Vector3d(1, 1, 0));
  EXPECT_NEAR(TranslationErrorMm(a, b), 3.0, 1e-9);
  EXPECT_NEAR(RotationErrorDeg(a, b), 2.5, 1e-9);
  EXPECT_DOUBLE_EQ(RotationErrorDeg(a, a), 0.0);
}

}  // namespace
}  // namespace grasp::calibrate
