// Rotation helpers shared by the hand-eye solvers: projection onto SO(3), a robust rotation mean, and the
// errors between two transforms that the benchmark and the tests report.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Geometry>

#include <grasp/core/math.h>

namespace grasp::calibrate {

// Degrees per radian, as the hand-eye code has always computed it (180 / kPi).
inline constexpr double kDegPerRad = 180.0 / kPi;

// The rotation nearest to `m` in the Frobenius norm (SVD, determinant forced to +1).
Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m);

// Chordal mean of rotations after keeping those within `inlier_deg` of the candidate that has the most such
// neighbours (per-view PnP rotations flip now and then on small boards). nullopt for an empty input.
std::optional<Eigen::Matrix3d> RobustRotationMean(const std::vector<Eigen::Matrix3d>& rs, double inlier_deg = 5);

// Rotation (degrees) and translation (millimetres) between two transforms.
double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);
double TranslationErrorMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b);

}  // namespace grasp::calibrate
