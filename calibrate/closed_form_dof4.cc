#include <grasp/calibrate/closed_form_dof4.h>

#include <algorithm>
#include <cmath>

#include <Eigen/SVD>

#include <grasp/calibrate/closed_form_kabsch.h>
#include <grasp/calibrate/rotations.h>

namespace grasp::calibrate {

std::optional<HandEyeEstimate> ClosedFormDof4(const HandEyeProblem& p,
                                              const std::vector<std::optional<Eigen::Isometry3d>>& cm,
                                              ClosedForm* method) {
  // c_i = R_Z (R_Bi t_M + t_Bi) + t_Z with Z = inverse(C), R_Bi = Rz(theta_i):
  //   c_i = A t_Bi + cos(theta_i) a + sin(theta_i) b + d,   A = R_Z, a = A (t_Mx, t_My, 0), b = A (-t_My, t_Mx, 0),
  //   d = A (0, 0, t_Mz) + t_Z. Linear in (A, a, b, d): 18 unknowns, 3 equations a view.
  std::vector<int> idx;
  for (int i = 0; i < p.NumViews(); ++i)
    if (cm[i]) idx.push_back(i);
  if (idx.size() < 4) return std::nullopt;
  const int n = static_cast<int>(idx.size());
  Eigen::MatrixXd lhs = Eigen::MatrixXd::Zero(3 * n, 18);
  Eigen::VectorXd rhs(3 * n);
  for (int k = 0; k < n; ++k) {
    const int i = idx[k];
    const Eigen::Vector3d t = p.arm_poses[i].translation();
    const double th = std::atan2(p.arm_poses[i].linear()(1, 0), p.arm_poses[i].linear()(0, 0));
    for (int r = 0; r < 3; ++r) {
      const int row = 3 * k + r;
      for (int c = 0; c < 3; ++c) lhs(row, 3 * r + c) = t[c];  // A row-major
      lhs(row, 9 + r) = std::cos(th);
      lhs(row, 12 + r) = std::sin(th);
      lhs(row, 15 + r) = 1;
      rhs[row] = cm[i]->translation()[r];
    }
  }
  // Columns scaled to unit norm, so that the rank test does not depend on units.
  const Eigen::VectorXd col_norm = lhs.colwise().norm().transpose().cwiseMax(1e-12);
  Eigen::JacobiSVD<Eigen::MatrixXd> sv(lhs * col_norm.cwiseInverse().asDiagonal());
  // Four or five views give 12 or 15 equations for the 18 unknowns: rank-deficient by count (and only that many
  // singular values: reading the 18th was out of bounds, found by the sanitized suite's calibration session).
  const Eigen::VectorXd& sing = sv.singularValues();
  if (sing.size() < 18 || sing(17) < 1e-3 * sing(0)) {
    if (method) *method = ClosedForm::kDof4Kabsch;
    return ClosedFormKabsch(p, cm, idx);
  }
  const auto cod = lhs.completeOrthogonalDecomposition();
  const Eigen::VectorXd x = cod.solve(rhs);
  Eigen::Matrix3d a_raw;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) a_raw(r, c) = x[3 * r + c];
  if (!a_raw.allFinite() || a_raw.norm() < 1e-9) return std::nullopt;
  const Eigen::Matrix3d rz = NearestRotation(a_raw);
  // With A a rotation now, refit a, b, d (9 unknowns).
  Eigen::MatrixXd l2 = Eigen::MatrixXd::Zero(3 * n, 9);
  Eigen::VectorXd r2(3 * n);
  for (int k = 0; k < n; ++k) {
    const int i = idx[k];
    const double th = std::atan2(p.arm_poses[i].linear()(1, 0), p.arm_poses[i].linear()(0, 0));
    const Eigen::Vector3d y = cm[i]->translation() - rz * p.arm_poses[i].translation();
    for (int r = 0; r < 3; ++r) {
      l2(3 * k + r, r) = std::cos(th);
      l2(3 * k + r, 3 + r) = std::sin(th);
      l2(3 * k + r, 6 + r) = 1;
      r2[3 * k + r] = y[r];
    }
  }
  const Eigen::VectorXd abd = l2.completeOrthogonalDecomposition().solve(r2);
  const Eigen::Vector3d a = rz.transpose() * abd.segment<3>(0), b = rz.transpose() * abd.segment<3>(3);
  const double tmx = 0.5 * (a.x() + b.y()), tmy = 0.5 * (a.y() - b.x());
  double tmz = 0;
  if (FixesMarkerZ(p)) tmz = *p.facts.marker_z_in_flange_m;
  Eigen::Vector3d tm(tmx, tmy, tmz);
  const Eigen::Vector3d tz = abd.segment<3>(6) - rz * Eigen::Vector3d(0, 0, tmz);
  HandEyeEstimate e;
  Eigen::Isometry3d z = Eigen::Isometry3d::Identity();
  z.linear() = rz;
  z.translation() = tz;
  e.camera_pose = z.inverse();
  // R_M from the PnP rotations, robustly: R_M = R_Bi^T R_Z^T R_cm_i.
  std::vector<Eigen::Matrix3d> rms;
  for (int i : idx) rms.push_back(p.arm_poses[i].linear().transpose() * rz.transpose() * cm[i]->linear());
  const auto rm = RobustRotationMean(rms);
  if (!rm) return std::nullopt;
  e.marker_pose.linear() = *rm;
  e.marker_pose.translation() = tm;
  if (FixesCameraZ(p)) e = ApplyHeightFact(p, e);
  if (!e.camera_pose.matrix().allFinite() || !e.marker_pose.matrix().allFinite()) return std::nullopt;
  if (method) *method = ClosedForm::kDof4Linear;
  return e;
}

}  // namespace grasp::calibrate
