// The hand-eye bundle adjustment's cost functions (Ceres auto-diff functors), one struct per kind of residual.
// Parameter blocks: camera pose C as (quaternion x y z w, translation), marker pose M likewise, and a per-view
// correction of the arm's reported pose (rotation vector w, translation v) in the base frame.
#pragma once

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/Geometry>

#include <grasp/calibrate/markers.h>

namespace grasp::calibrate::costs {

// Corner reprojection, view i, corner k at p_k in the marker frame (C, M unknown; B_i the arm's pose, known):
//   p_F = R_M p_k + t_M                 (marker -> flange for eye_to_hand, -> base for eye_in_hand)
//   p_A = R_Bi p_F + t_Bi               (-> base | flange)
//   p_c = R_C^T (p_A - t_C)             (-> camera)
//   r   = (pi(K, dist; p_c) - u_ik) / sigma_px          (2 residuals, pixels in units of sigma)
//   With the arm's noise modelled, the reported base_from_flange (R, t) is corrected by a per-view (w, v):
//   base_from_flange = (Exp(w) R, t + v), and B_i is that (eye_to_hand) or its inverse (eye_in_hand).
struct CornerReprojection {
  CornerReprojection(const Eigen::Vector3d& p_marker, const Eigen::Isometry3d& b, const CameraFile* cam,
                     const Eigen::Vector2d& observed, double sigma_px, bool b_is_inverse)
      : p_marker_(p_marker),
        r_b_(b.linear()),
        t_b_(b.translation()),
        cam_(cam),
        observed_(observed),
        inv_sigma_(1.0 / sigma_px),
        inverse_(b_is_inverse) {
    if (inverse_) {  // keep base_from_flange
      r_b_ = b.linear().transpose();
      t_b_ = -r_b_ * b.translation();
    }
  }

  template <typename T>
  bool operator()(const T* qc, const T* tc, const T* qm, const T* tm, const T* arm, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_c(qc), q_m(qm);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_c(tc), t_m(tm);
    // Corrected base_from_flange.
    T w[3] = {arm[0], arm[1], arm[2]};
    Eigen::Matrix<T, 3, 3, Eigen::RowMajor> exp_w;
    ceres::AngleAxisToRotationMatrix(w, ceres::RowMajorAdapter3x3(exp_w.data()));
    const Eigen::Matrix<T, 3, 3> r_bf = exp_w * r_b_.cast<T>();
    const Eigen::Matrix<T, 3, 1> t_bf = t_b_.cast<T>() + Eigen::Matrix<T, 3, 1>(arm[3], arm[4], arm[5]);
    const Eigen::Matrix<T, 3, 1> p_f = q_m * p_marker_.cast<T>() + t_m;
    const Eigen::Matrix<T, 3, 1> p_a =
        inverse_ ? Eigen::Matrix<T, 3, 1>(r_bf.transpose() * (p_f - t_bf)) : Eigen::Matrix<T, 3, 1>(r_bf * p_f + t_bf);
    const Eigen::Matrix<T, 3, 1> p_c = q_c.conjugate() * (p_a - t_c);
    if (p_c[2] < T(1e-6)) return false;
    T uv[2];
    cam_->ProjectT(p_c.data(), uv);
    residual[0] = (uv[0] - observed_.x()) * inv_sigma_;
    residual[1] = (uv[1] - observed_.y()) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& p_marker, const Eigen::Isometry3d& b, const CameraFile* cam,
                                     const Eigen::Vector2d& observed, double sigma_px, bool b_is_inverse) {
    return new ceres::AutoDiffCostFunction<CornerReprojection, 2, 4, 3, 4, 3, 6>(
        new CornerReprojection(p_marker, b, cam, observed, sigma_px, b_is_inverse));
  }

  Eigen::Vector3d p_marker_;
  Eigen::Matrix3d r_b_;
  Eigen::Vector3d t_b_;
  const CameraFile* cam_;
  Eigen::Vector2d observed_;
  double inv_sigma_;
  bool inverse_;
};

// The arm's repeatability as a prior on the per-view correction (w, v):  r = (w / sigma_rad, v / sigma_m)
struct ArmPrior {
  ArmPrior(double sigma_rad, double sigma_m) : inv_r_(1.0 / sigma_rad), inv_t_(1.0 / sigma_m) {}
  template <typename T>
  bool operator()(const T* arm, T* residual) const {
    for (int i = 0; i < 3; ++i) residual[i] = arm[i] * inv_r_, residual[3 + i] = arm[3 + i] * inv_t_;
    return true;
  }
  static ceres::CostFunction* Create(double sigma_rad, double sigma_m) {
    return new ceres::AutoDiffCostFunction<ArmPrior, 6, 6>(new ArmPrior(sigma_rad, sigma_m));
  }
  double inv_r_, inv_t_;
};

// A point of the camera's table plane must lie at the table's height in the base (eye_to_hand):
//   r = ((R_C p_c + t_C)_z - z_table) / sigma_m
struct TablePointResidual {
  TablePointResidual(const Eigen::Vector3d& p_in_camera, double z_table, double sigma)
      : p_(p_in_camera), z_(z_table), inv_sigma_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* qc, const T* tc, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_c(qc);
    const Eigen::Matrix<T, 3, 1> p_b = q_c * p_.cast<T>();
    residual[0] = (p_b[2] + tc[2] - T(z_)) * inv_sigma_;
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& p, double z, double sigma) {
    return new ceres::AutoDiffCostFunction<TablePointResidual, 1, 4, 3>(new TablePointResidual(p, z, sigma));
  }
  Eigen::Vector3d p_;
  double z_;
  double inv_sigma_;
};

// A point seen by the camera and touched by the tool (eye_to_hand):  r = (R_C p_c + t_C - p_base) / sigma_m
struct TouchedPointResidual {
  TouchedPointResidual(const Eigen::Vector3d& p_c, const Eigen::Vector3d& p_b, double sigma)
      : p_c_(p_c), p_b_(p_b), inv_sigma_(1.0 / sigma) {}
  template <typename T>
  bool operator()(const T* qc, const T* tc, T* residual) const {
    const Eigen::Map<const Eigen::Quaternion<T>> q_c(qc);
    const Eigen::Map<const Eigen::Matrix<T, 3, 1>> t_c(tc);
    const Eigen::Matrix<T, 3, 1> d = q_c * p_c_.cast<T>() + t_c - p_b_.cast<T>();
    for (int i = 0; i < 3; ++i) residual[i] = d[i] * inv_sigma_;
    return true;
  }
  static ceres::CostFunction* Create(const Eigen::Vector3d& p_c, const Eigen::Vector3d& p_b, double sigma) {
    return new ceres::AutoDiffCostFunction<TouchedPointResidual, 3, 4, 3>(new TouchedPointResidual(p_c, p_b, sigma));
  }
  Eigen::Vector3d p_c_, p_b_;
  double inv_sigma_;
};

}  // namespace grasp::calibrate::costs
