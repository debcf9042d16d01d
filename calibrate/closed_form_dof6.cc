#include <grasp/calibrate/closed_form_dof6.h>

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include <grasp/calibrate/rotations.h>

namespace grasp::calibrate {

std::optional<HandEyeEstimate> ClosedFormDof6(const HandEyeProblem& p,
                                              const std::vector<std::optional<Eigen::Isometry3d>>& cm) {
  std::vector<int> idx;
  for (int i = 0; i < p.NumViews(); ++i)
    if (cm[i]) idx.push_back(i);
  if (idx.size() < 3) return std::nullopt;
  // Rotations: R_cm_i = R_Z R_Bi R_M  <=>  R_Z R_Bi - R_cm_i R_M^T = 0, linear in vec(R_Z), vec(R_M^T):
  //   (R_Bi^T (x) I) vec(R_Z) - (I (x) R_cm_i) vec(R_M^T) = 0     (9 equations a view, 18 unknowns; null vector)
  auto solve_rot = [&](const std::vector<int>& use, Eigen::Matrix3d* rz, Eigen::Matrix3d* rmt) {
    Eigen::MatrixXd l = Eigen::MatrixXd::Zero(9 * use.size(), 18);
    for (size_t k = 0; k < use.size(); ++k) {
      const Eigen::Matrix3d rb = p.arm_poses[use[k]].linear(), ra = cm[use[k]]->linear();
      // Column-major vec: vec(Z Rb)_{(j,i)} = sum_m Z(i,m) Rb(m,j); vec(Ra X)_{(j,i)} = sum_m Ra(i,m) X(m,j).
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          const int row = 9 * k + 3 * j + i;
          for (int m = 0; m < 3; ++m) {
            l(row, 3 * m + i) += rb(m, j);
            l(row, 9 + 3 * j + m) -= ra(i, m);
          }
        }
    }
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(l, Eigen::ComputeFullV);
    const Eigen::VectorXd v = svd.matrixV().col(17);
    Eigen::Matrix3d z, x;
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) z(r, c) = v[3 * c + r], x(r, c) = v[9 + 3 * c + r];
    const double s = (z.determinant() < 0 ? -1.0 : 1.0);
    *rz = NearestRotation(s * z);
    *rmt = NearestRotation(s * x);
  };
  Eigen::Matrix3d rz, rmt;
  solve_rot(idx, &rz, &rmt);
  // Second pass over the views that agree within 5 degrees (PnP rotations flip now and then).
  std::vector<int> good;
  for (int i : idx) {
    const Eigen::Matrix3d d = (rz * p.arm_poses[i].linear() * rmt.transpose()).transpose() * cm[i]->linear();
    if (std::acos(std::clamp((d.trace() - 1) / 2, -1.0, 1.0)) < 5 / kDegPerRad) good.push_back(i);
  }
  if (good.size() >= 3 && good.size() < idx.size())
    solve_rot(good, &rz, &rmt);
  else
    good = idx;
  const Eigen::Matrix3d rm = rmt.transpose();
  // Translations: c_i = R_Z R_Bi t_M + t_Z + R_Z t_Bi  (6 unknowns).
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(3 * good.size(), 6);
  Eigen::VectorXd r(3 * good.size());
  for (size_t k = 0; k < good.size(); ++k) {
    const int i = good[k];
    l.block<3, 3>(3 * k, 0) = rz * p.arm_poses[i].linear();
    l.block<3, 3>(3 * k, 3) = Eigen::Matrix3d::Identity();
    r.segment<3>(3 * k) = cm[i]->translation() - rz * p.arm_poses[i].translation();
  }
  const Eigen::VectorXd x = l.completeOrthogonalDecomposition().solve(r);
  Eigen::Isometry3d z = Eigen::Isometry3d::Identity();
  z.linear() = rz;
  z.translation() = x.segment<3>(3);
  HandEyeEstimate e;
  e.camera_pose = z.inverse();
  e.marker_pose.linear() = rm;
  e.marker_pose.translation() = x.segment<3>(0);
  if (!e.camera_pose.matrix().allFinite() || !e.marker_pose.matrix().allFinite()) return std::nullopt;
  return e;
}

}  // namespace grasp::calibrate
