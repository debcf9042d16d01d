#include <grasp/calibrate/rotations.h>

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

namespace grasp::calibrate {

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

std::optional<Eigen::Matrix3d> RobustRotationMean(const std::vector<Eigen::Matrix3d>& rs, double inlier_deg) {
  if (rs.empty()) return std::nullopt;
  size_t best = 0;
  int best_count = -1;
  const double cos_thr = std::cos(inlier_deg / kDegPerRad);
  auto close = [&](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return ((a.transpose() * b).trace() - 1) / 2 > cos_thr;
  };
  for (size_t i = 0; i < rs.size(); ++i) {
    int count = 0;
    for (const auto& r : rs) count += close(rs[i], r);
    if (count > best_count) best_count = count, best = i;
  }
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& r : rs)
    if (close(rs[best], r)) sum += r;
  return NearestRotation(sum);
}

double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Matrix3d d = a.linear().transpose() * b.linear();
  return std::acos(std::clamp((d.trace() - 1) / 2, -1.0, 1.0)) * kDegPerRad;
}

double TranslationErrorMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() * 1e3;
}

}  // namespace grasp::calibrate
