#include <grasp/calibrate/hand_eye.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>

#include <ceres/ceres.h>
#include <ceres/rotation.h>
#include <Eigen/SVD>
#include <opencv2/calib3d.hpp>

#include <grasp/core/io_util.h>

namespace grasp::calib {

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

Eigen::Matrix3d NearestRotation(const Eigen::Matrix3d& m) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(m, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1 : 1;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

// Chordal mean of rotations after keeping those within `inlier_deg` of the candidate that has the most such
// neighbours (per-view PnP rotations flip now and then on small boards).
std::optional<Eigen::Matrix3d> RobustRotationMean(const std::vector<Eigen::Matrix3d>& rs, double inlier_deg = 5) {
  if (rs.empty()) return std::nullopt;
  size_t best = 0;
  int best_count = -1;
  const double cos_thr = std::cos(inlier_deg / kRadToDeg);
  auto close = [&](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return ((a.transpose() * b).trace() - 1) / 2 > cos_thr;
  };
  for (size_t i = 0; i < rs.size(); ++i) {
    int c = 0;
    for (const auto& r : rs) c += close(rs[i], r);
    if (c > best_count) best_count = c, best = i;
  }
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (const auto& r : rs)
    if (close(rs[best], r)) sum += r;
  return NearestRotation(sum);
}

template <typename T>
void ProjectDistorted(const CameraModel& cam, const T* p, T* uv) {
  const T x = p[0] / p[2], y = p[1] / p[2];
  const T r2 = x * x + y * y;
  const auto& d = cam.distortion;
  const T radial = T(1) + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const T xd = x * radial + T(2 * d[2]) * x * y + T(d[3]) * (r2 + T(2) * x * x);
  const T yd = y * radial + T(d[2]) * (r2 + T(2) * y * y) + T(2 * d[3]) * x * y;
  uv[0] = T(cam.intrinsics.fx) * xd + T(cam.intrinsics.cx);
  uv[1] = T(cam.intrinsics.fy) * yd + T(cam.intrinsics.cy);
}

// Corner reprojection, view i, corner k at p_k in the marker frame (C, M unknown; B_i the arm's pose, known):
//   p_F = R_M p_k + t_M                 (marker -> flange for eye_to_hand, -> base for eye_in_hand)
//   p_A = R_Bi p_F + t_Bi               (-> base | flange)
//   p_c = R_C^T (p_A - t_C)             (-> camera)
//   r   = (pi(K, dist; p_c) - u_ik) / sigma_px          (2 residuals, pixels in units of sigma)
//   With the arm's noise modelled, the reported base_from_flange (R, t) is corrected by a per-view (w, v):
//   base_from_flange = (Exp(w) R, t + v), and B_i is that (eye_to_hand) or its inverse (eye_in_hand).
struct CornerReprojection {
  CornerReprojection(const Eigen::Vector3d& p_marker, const Eigen::Isometry3d& b, const CameraModel* cam,
                     const Eigen::Vector2d& observed, double sigma_px, bool b_is_inverse)
      : p_marker_(p_marker), r_b_(b.linear()), t_b_(b.translation()), cam_(cam), observed_(observed),
        inv_sigma_(1.0 / sigma_px), inverse_(b_is_inverse) {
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
    ProjectDistorted(*cam_, p_c.data(), uv);
    residual[0] = (uv[0] - observed_.x()) * inv_sigma_;
    residual[1] = (uv[1] - observed_.y()) * inv_sigma_;
    return true;
  }

  static ceres::CostFunction* Create(const Eigen::Vector3d& p_marker, const Eigen::Isometry3d& b,
                                     const CameraModel* cam, const Eigen::Vector2d& observed, double sigma_px,
                                     bool b_is_inverse) {
    return new ceres::AutoDiffCostFunction<CornerReprojection, 2, 4, 3, 4, 3, 6>(
        new CornerReprojection(p_marker, b, cam, observed, sigma_px, b_is_inverse));
  }

  Eigen::Vector3d p_marker_;
  Eigen::Matrix3d r_b_;
  Eigen::Vector3d t_b_;
  const CameraModel* cam_;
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

struct Params {
  double qc[4], tc[3], qm[4], tm[3];
  explicit Params(const HandEyeEstimate& e) {
    const Eigen::Quaterniond a(e.c.linear()), b(e.m.linear());
    std::copy(a.coeffs().data(), a.coeffs().data() + 4, qc);
    std::copy(b.coeffs().data(), b.coeffs().data() + 4, qm);
    for (int i = 0; i < 3; ++i) tc[i] = e.c.translation()[i], tm[i] = e.m.translation()[i];
  }
  HandEyeEstimate Get() const {
    HandEyeEstimate e;
    e.c.linear() = Eigen::Quaterniond(qc[3], qc[0], qc[1], qc[2]).normalized().toRotationMatrix();
    e.m.linear() = Eigen::Quaterniond(qm[3], qm[0], qm[1], qm[2]).normalized().toRotationMatrix();
    e.c.translation() = Eigen::Vector3d(tc[0], tc[1], tc[2]);
    e.m.translation() = Eigen::Vector3d(tm[0], tm[1], tm[2]);
    return e;
  }
};

// Which height fact fixes a translation coordinate: 2 = z of M (eye_to_hand), z of C (eye_in_hand).
bool FixesMz(const HandEyeProblem& p) {
  return p.setup == HandEyeSetup::kEyeToHand && p.facts.marker_z_in_flange_m.has_value();
}
bool FixesCz(const HandEyeProblem& p) {
  return p.setup == HandEyeSetup::kEyeInHand && p.facts.camera_z_in_flange_m.has_value();
}

std::string Fmt(double v, int prec = 4) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

}  // namespace

void HandEyeOptions::Check() const {
  if (!(corner_sigma_px > 0)) throw InputError("hand-eye: corner_sigma_px must be positive");
  if (!(huber_sigmas > 0)) throw InputError("hand-eye: huber_sigmas must be positive");
  if (model_arm_noise && !(arm_sigma_mm > 0 && arm_sigma_deg > 0))
    throw InputError("hand-eye: arm_sigma_mm and arm_sigma_deg must be positive when the arm's noise is modelled");
  if (max_iterations < 1) throw InputError("hand-eye: max_iterations must be at least 1");
  observability.Check();
}

std::string CName(HandEyeSetup s) { return s == HandEyeSetup::kEyeToHand ? "base_from_camera" : "flange_from_camera"; }
std::string MName(HandEyeSetup s) { return s == HandEyeSetup::kEyeToHand ? "flange_from_marker" : "base_from_marker"; }

std::vector<ParameterName> TangentNames(HandEyeSetup setup) {
  const bool e2h = setup == HandEyeSetup::kEyeToHand;
  const std::string a = e2h ? "the base" : "the flange", f = e2h ? "the flange" : "the base";
  const std::string a_in = e2h ? "in the base" : "on the flange", f_in = e2h ? "on the flange" : "in the base";
  std::vector<ParameterName> n;
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("camera rotation about ") + a + "'s " + ax, false});
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("camera ") + ax + " " + a_in, true});
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("marker rotation about ") + f + "'s " + ax, false});
  for (const char* ax : {"x", "y", "z"}) n.push_back({std::string("marker ") + ax + " " + f_in, true});
  return n;
}

HandEyeProblem ProblemFromRecording(const Recording& r, std::vector<std::string>* dropped) {
  HandEyeProblem p;
  p.setup = r.setup;
  p.marker = r.marker;
  p.camera = r.camera;
  p.facts = r.facts;
  for (const auto& v : r.views) {
    if (!v.corners || v.corners->size() < 4) {
      if (dropped) dropped->push_back(v.name);
      continue;
    }
    p.view_names.push_back(v.name);
    p.b.push_back(r.setup == HandEyeSetup::kEyeToHand ? v.base_from_flange : v.base_from_flange.inverse());
    p.corners.push_back(*v.corners);
  }
  return p;
}

std::vector<std::optional<Eigen::Isometry3d>> CameraFromMarkerPnP(const HandEyeProblem& p) {
  std::vector<std::optional<Eigen::Isometry3d>> out;
  for (const auto& c : p.corners) out.push_back(EstimateCameraFromMarker(c, p.marker, p.camera));
  return out;
}

bool IsFourAxisMotion(const HandEyeProblem& p, double tol_rad) {
  for (const auto& b : p.b)
    if (std::acos(std::clamp(b.linear()(2, 2), -1.0, 1.0)) > tol_rad) return false;
  return true;
}

namespace {
// A start for motions too poor for the linear forms (a line, no turning): the camera's rotation by Kabsch between
// the arm's displacements and the marker's displacements seen by the camera (exact when the flange never turns;
// a line leaves the rotation about it to the completion of the nearest rotation), the marker's rotation from the
// first view, its offset 0 (or the height fact) and the camera's position from the mean.
std::optional<HandEyeEstimate> KabschStart(const HandEyeProblem& p,
                                           const std::vector<std::optional<Eigen::Isometry3d>>& cm,
                                           const std::vector<int>& idx) {
  Eigen::Vector3d mb = Eigen::Vector3d::Zero(), mc = Eigen::Vector3d::Zero();
  for (int i : idx) mb += p.b[i].translation(), mc += cm[i]->translation();
  mb /= idx.size();
  mc /= idx.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();  // sum (c_i - mc)(b_i - mb)^T ~ R_Z
  for (int i : idx) cov += (cm[i]->translation() - mc) * (p.b[i].translation() - mb).transpose();
  if (cov.norm() < 1e-12) cov = cm[idx[0]]->linear() * p.b[idx[0]].linear().transpose();
  const Eigen::Matrix3d rz = NearestRotation(cov);
  HandEyeEstimate e;
  e.m.linear() = p.b[idx[0]].linear().transpose() * rz.transpose() * cm[idx[0]]->linear();
  e.m.translation() = Eigen::Vector3d(0, 0, FixesMz(p) ? *p.facts.marker_z_in_flange_m : 0.0);
  Eigen::Vector3d tz = Eigen::Vector3d::Zero();
  for (int i : idx) tz += cm[i]->translation() - rz * (p.b[i] * e.m.translation());
  Eigen::Isometry3d z = Eigen::Isometry3d::Identity();
  z.linear() = rz;
  z.translation() = tz / idx.size();
  e.c = z.inverse();
  if (!e.c.matrix().allFinite() || !e.m.matrix().allFinite()) return std::nullopt;
  return e;
}
}  // namespace

std::optional<HandEyeEstimate> ClosedFormDof4(const HandEyeProblem& p,
                                              const std::vector<std::optional<Eigen::Isometry3d>>& cm) {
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
    const Eigen::Vector3d t = p.b[i].translation();
    const double th = std::atan2(p.b[i].linear()(1, 0), p.b[i].linear()(0, 0));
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
  if (sv.singularValues()(17) < 1e-3 * sv.singularValues()(0)) return KabschStart(p, cm, idx);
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
    const double th = std::atan2(p.b[i].linear()(1, 0), p.b[i].linear()(0, 0));
    const Eigen::Vector3d y = cm[i]->translation() - rz * p.b[i].translation();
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
  if (FixesMz(p)) tmz = *p.facts.marker_z_in_flange_m;
  Eigen::Vector3d tm(tmx, tmy, tmz);
  const Eigen::Vector3d tz = abd.segment<3>(6) - rz * Eigen::Vector3d(0, 0, tmz);
  HandEyeEstimate e;
  Eigen::Isometry3d z = Eigen::Isometry3d::Identity();
  z.linear() = rz;
  z.translation() = tz;
  e.c = z.inverse();
  // R_M from the PnP rotations, robustly: R_M = R_Bi^T R_Z^T R_cm_i.
  std::vector<Eigen::Matrix3d> rms;
  for (int i : idx) rms.push_back(p.b[i].linear().transpose() * rz.transpose() * cm[i]->linear());
  const auto rm = RobustRotationMean(rms);
  if (!rm) return std::nullopt;
  e.m.linear() = *rm;
  e.m.translation() = tm;
  if (FixesCz(p)) e = ApplyHeightFact(p, e);
  if (!e.c.matrix().allFinite() || !e.m.matrix().allFinite()) return std::nullopt;
  return e;
}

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
      const Eigen::Matrix3d rb = p.b[use[k]].linear(), ra = cm[use[k]]->linear();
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
    const Eigen::Matrix3d d = (rz * p.b[i].linear() * rmt.transpose()).transpose() * cm[i]->linear();
    if (std::acos(std::clamp((d.trace() - 1) / 2, -1.0, 1.0)) < 5 / kRadToDeg) good.push_back(i);
  }
  if (good.size() >= 3 && good.size() < idx.size()) solve_rot(good, &rz, &rmt);
  else good = idx;
  const Eigen::Matrix3d rm = rmt.transpose();
  // Translations: c_i = R_Z R_Bi t_M + t_Z + R_Z t_Bi  (6 unknowns).
  Eigen::MatrixXd l = Eigen::MatrixXd::Zero(3 * good.size(), 6);
  Eigen::VectorXd r(3 * good.size());
  for (size_t k = 0; k < good.size(); ++k) {
    const int i = good[k];
    l.block<3, 3>(3 * k, 0) = rz * p.b[i].linear();
    l.block<3, 3>(3 * k, 3) = Eigen::Matrix3d::Identity();
    r.segment<3>(3 * k) = cm[i]->translation() - rz * p.b[i].translation();
  }
  const Eigen::VectorXd x = l.completeOrthogonalDecomposition().solve(r);
  Eigen::Isometry3d z = Eigen::Isometry3d::Identity();
  z.linear() = rz;
  z.translation() = x.segment<3>(3);
  HandEyeEstimate e;
  e.c = z.inverse();
  e.m.linear() = rm;
  e.m.translation() = x.segment<3>(0);
  if (!e.c.matrix().allFinite() || !e.m.matrix().allFinite()) return std::nullopt;
  return e;
}

HandEyeEstimate ApplyHeightFact(const HandEyeProblem& p, HandEyeEstimate e) {
  // The 4-axis null direction: for eye_to_hand, raising the marker on the flange by d and the camera in the base
  // by d leaves every image unchanged; for eye_in_hand, the camera on the flange and the marker in the base.
  if (FixesMz(p)) {
    const double d = *p.facts.marker_z_in_flange_m - e.m.translation().z();
    e.m.translation().z() += d;
    e.c.translation().z() += d;
  } else if (FixesCz(p)) {
    const double d = *p.facts.camera_z_in_flange_m - e.c.translation().z();
    e.c.translation().z() += d;
    e.m.translation().z() += d;
  }
  return e;
}

ViewResiduals ViewErrors(const HandEyeProblem& p, int view, const HandEyeEstimate& e) {
  ViewResiduals out;
  const Eigen::Isometry3d camera_from_marker = e.c.inverse() * p.b[view] * e.m;
  const Eigen::Vector3d n = camera_from_marker.linear().col(2);
  const Eigen::Vector3d o = camera_from_marker.translation();
  const auto& obs = p.corners[view];
  for (size_t k = 0; k < obs.size(); ++k) {
    const Eigen::Vector3d pc = camera_from_marker * p.marker.CornerInMarker(obs.ids[k]);
    out.px.push_back((p.camera.Project(pc) - obs.pixels[k]).norm());
    // The observed pixel's ray met with the predicted marker plane.
    const Eigen::Vector2d u = p.camera.Undistort(obs.pixels[k]);
    const Eigen::Vector3d ray(u.x(), u.y(), 1.0);
    const double denom = n.dot(ray);
    out.mm.push_back(std::abs(denom) > 1e-9 ? (ray * (n.dot(o) / denom) - pc).norm() * 1e3 : NAN);
  }
  return out;
}

double RotationErrorDeg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Matrix3d d = a.linear().transpose() * b.linear();
  return std::acos(std::clamp((d.trace() - 1) / 2, -1.0, 1.0)) * kRadToDeg;
}

double TranslationErrorMm(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.translation() - b.translation()).norm() * 1e3;
}

HandEyeReport RefineHandEye(const HandEyeProblem& p, const HandEyeEstimate& start, const HandEyeOptions& options) {
  options.Check();
  HandEyeReport rep;
  rep.start = start;
  if (p.setup == HandEyeSetup::kEyeInHand && (p.facts.table_plane || !p.facts.touched_points.empty()))
    throw InputError("hand-eye: table-plane and touched-point facts are for eye_to_hand recordings");
  if (p.setup == HandEyeSetup::kEyeToHand && p.facts.camera_z_in_flange_m)
    throw InputError("hand-eye: camera_z_in_flange_m is a fact for eye_in_hand; eye_to_hand uses marker_z_in_flange_m");
  if (p.setup == HandEyeSetup::kEyeInHand && p.facts.marker_z_in_flange_m)
    throw InputError("hand-eye: marker_z_in_flange_m is a fact for eye_to_hand; eye_in_hand uses camera_z_in_flange_m");
  Params x(ApplyHeightFact(p, start));
  std::vector<std::string> fixed;
  int corners = 0, views = 0;
  // The problem with the robust loss (for the solve) or without (for the information matrix: a robust loss at a
  // poor fit would hide information that the data holds).
  const bool dof4 = IsFourAxisMotion(p);
  const bool inverse = p.setup == HandEyeSetup::kEyeInHand;
  std::vector<std::array<double, 6>> arm(p.NumViews(), std::array<double, 6>{0, 0, 0, 0, 0, 0});
  std::vector<double*> arm_blocks;
  auto build = [&](ceres::Problem* problem, bool robust) {
    fixed.clear();
    arm_blocks.clear();
    corners = views = 0;
    ceres::LossFunction* loss = robust ? new ceres::HuberLoss(options.huber_sigmas) : nullptr;  // shared, owned
    for (int i = 0; i < p.NumViews(); ++i) {
      if (p.corners[i].size() == 0) continue;
      ++views;
      for (size_t k = 0; k < p.corners[i].size(); ++k) {
        problem->AddResidualBlock(
            CornerReprojection::Create(p.marker.CornerInMarker(p.corners[i].ids[k]), p.b[i], &p.camera,
                                       p.corners[i].pixels[k], options.corner_sigma_px, inverse),
            loss, x.qc, x.tc, x.qm, x.tm, arm[i].data());
        ++corners;
      }
      if (options.model_arm_noise) {
        problem->AddResidualBlock(ArmPrior::Create(options.arm_sigma_deg * M_PI / 180, options.arm_sigma_mm * 1e-3),
                                  nullptr, arm[i].data());
        // A 4-axis arm's pose only errs in its yaw and position.
        if (dof4) problem->SetManifold(arm[i].data(), new ceres::SubsetManifold(6, {0, 1}));
        arm_blocks.push_back(arm[i].data());
      } else {
        problem->SetParameterBlockConstant(arm[i].data());
      }
    }
    if (views == 0) {
      delete loss;
      return;
    }
    if (p.facts.table_plane) {
      const auto& tp = *p.facts.table_plane;
      const Eigen::Vector3d n = tp.plane_in_camera.normal;
      // Three points of the camera's plane around the optical axis, 0.1 m apart.
      const Eigen::Vector3d p0 = std::abs(n.z()) > 1e-6
                                     ? Eigen::Vector3d(0, 0, -tp.plane_in_camera.offset_m / n.z())
                                     : Eigen::Vector3d(-tp.plane_in_camera.offset_m * n);
      const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
      for (const Eigen::Vector3d& q : {p0, Eigen::Vector3d(p0 + 0.1 * u), Eigen::Vector3d(p0 + 0.1 * v)})
        problem->AddResidualBlock(TablePointResidual::Create(q, tp.z_in_base_m, tp.sigma_m), nullptr, x.qc, x.tc);
      fixed.push_back("table plane at z = " + Fmt(tp.z_in_base_m) + " m in the base, seen by the camera");
    }
    for (const auto& t : p.facts.touched_points)
      problem->AddResidualBlock(TouchedPointResidual::Create(t.p_in_camera, t.p_in_base, t.sigma_m), nullptr, x.qc,
                                x.tc);
    if (!p.facts.touched_points.empty())
      fixed.push_back(std::to_string(p.facts.touched_points.size()) + " touched point(s)");
    problem->SetManifold(x.qc, new ceres::EigenQuaternionManifold);
    problem->SetManifold(x.qm, new ceres::EigenQuaternionManifold);
    if (FixesMz(p)) {
      problem->SetManifold(x.tm, new ceres::SubsetManifold(3, {2}));
      fixed.push_back("marker z on the flange = " + Fmt(*p.facts.marker_z_in_flange_m) + " m (given)");
    }
    if (FixesCz(p)) {
      problem->SetManifold(x.tc, new ceres::SubsetManifold(3, {2}));
      fixed.push_back("camera z on the flange = " + Fmt(*p.facts.camera_z_in_flange_m) + " m (given)");
    }
  };
  ceres::Problem problem;
  build(&problem, true);
  if (views == 0) {
    rep.message = "no view has marker corners";
    return rep;
  }
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.num_threads = 1;
  so.function_tolerance = 1e-12;
  so.parameter_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  rep.initial_cost = summary.initial_cost;
  rep.final_cost = summary.final_cost;
  rep.iterations = static_cast<int>(summary.iterations.size());
  rep.views_used = views;
  rep.corners_used = corners;
  rep.estimate = x.Get();
  if (summary.termination_type == ceres::FAILURE || !rep.estimate.c.matrix().allFinite()) {
    rep.message = "the bundle adjustment failed: " + summary.message;
    return rep;
  }
  double sum_px = 0, sum_mm = 0;
  int cnt = 0;
  for (int i = 0; i < p.NumViews(); ++i) {
    const ViewResiduals vr = ViewErrors(p, i, rep.estimate);
    for (size_t k = 0; k < vr.px.size(); ++k) {
      sum_px += vr.px[k] * vr.px[k];
      if (std::isfinite(vr.mm[k])) sum_mm += vr.mm[k] * vr.mm[k];
      ++cnt;
    }
  }
  rep.rms_px = cnt ? std::sqrt(sum_px / cnt) : 0;
  rep.rms_mm = cnt ? std::sqrt(sum_mm / cnt) : 0;

  // Observability: the Jacobian (tangent coordinates, robust loss applied) at the solution.
  ceres::Problem::EvaluateOptions eo;
  ceres::CRSMatrix crs;
  double cost = 0;
  ceres::Problem plain;
  build(&plain, false);
  eo.parameter_blocks = {x.qc, x.tc, x.qm, x.tm};
  for (double* a : arm_blocks) eo.parameter_blocks.push_back(a);
  plain.Evaluate(eo, &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jac(r, crs.cols[k]) = crs.values[k];
  // The arm's corrections are nuisance parameters: marginalise them out (Schur complement).
  const int nm = 12 - (FixesCz(p) ? 1 : 0) - (FixesMz(p) ? 1 : 0);
  const Eigen::MatrixXd h = jac.transpose() * jac;
  Eigen::MatrixXd info = h.topLeftCorner(nm, nm);
  const int nv = static_cast<int>(h.cols()) - nm;
  if (nv > 0) {
    const Eigen::MatrixXd hvv = h.bottomRightCorner(nv, nv), hmv = h.topRightCorner(nm, nv);
    info -= hmv * hvv.ldlt().solve(hmv.transpose());
  }
  std::vector<ParameterName> all = TangentNames(p.setup), names;
  for (int i = 0; i < 12; ++i) {
    if (FixesCz(p) && i == 5) continue;
    if (FixesMz(p) && i == 11) continue;
    names.push_back(all[i]);
  }
  const InformationAnalysis ia = AnalyseInformationMatrix(info, names, options.observability);
  rep.observability = ia.observability;
  rep.observability.fixed = fixed;
  if (!rep.observability.observable) {
    std::string words;
    for (const auto& w : rep.observability.unobservable) words += (words.empty() ? "" : "; ") + w;
    rep.message = "the recording does not determine the calibration: " + words;
    if (p.setup == HandEyeSetup::kEyeToHand && IsFourAxisMotion(p) && !p.facts.Any())
      rep.message +=
          ". A 4-axis arm only turns the marker about the vertical: give the marker's measured height on the flange "
          "(facts.marker_z_in_flange_m / --marker-z-m), a table plane seen by the camera, or a touched point";
    else if (p.setup == HandEyeSetup::kEyeInHand && IsFourAxisMotion(p) && !p.facts.Any())
      rep.message += ". Give the camera's measured height on the flange (facts.camera_z_in_flange_m)";
    else
      rep.message += ". Record poses that turn and move the marker along more directions";
    return rep;
  }
  rep.success = true;

  if (options.compute_covariance) {
    ceres::Covariance::Options co;
    co.algorithm_type = ceres::DENSE_SVD;
    co.num_threads = 1;
    ceres::Covariance cov(co);
    std::vector<std::pair<const double*, const double*>> blocks;
    const double* ps[4] = {x.qc, x.tc, x.qm, x.tm};
    for (const double* a : ps) blocks.emplace_back(a, a);
    if (cov.Compute(blocks, &problem)) {
      // A posteriori variance factor: the residuals were scaled by the assumed sigma.
      const int dof = 2 * corners - static_cast<int>(names.size());
      const double s2 = dof > 0 ? 2 * summary.final_cost / dof : 1.0;
      const char* ax[3] = {"x", "y", "z"};
      const std::string cn = CName(p.setup), mn = MName(p.setup);
      auto rot = [&](const double* q, const std::string& name) {
        double m[9];
        cov.GetCovarianceMatrixInTangentSpace({q}, m);
        // Ceres' quaternion tangent delta turns by 2 |delta|.
        for (int i = 0; i < 3; ++i) rep.stddev[name + ".r" + ax[i] + "_deg"] = 2 * std::sqrt(s2 * m[4 * i]) * kRadToDeg;
      };
      auto trans = [&](const double* t, const std::string& name, bool z_fixed) {
        const int dim = z_fixed ? 2 : 3;
        std::vector<double> m(dim * dim);
        cov.GetCovarianceMatrixInTangentSpace({t}, m.data());
        for (int i = 0; i < dim; ++i) rep.stddev[name + ".t" + ax[i] + "_m"] = std::sqrt(s2 * m[(dim + 1) * i]);
      };
      rot(x.qc, cn);
      trans(x.tc, cn, FixesCz(p));
      rot(x.qm, mn);
      trans(x.tm, mn, FixesMz(p));
    }
  }
  return rep;
}

LeaveOneOut LeaveOneOutResiduals(const HandEyeProblem& p,
                                 const std::function<std::optional<HandEyeEstimate>(const HandEyeProblem&)>& solve) {
  LeaveOneOut out;
  double sp = 0, sm = 0;
  int n = 0;
  for (int i = 0; i < p.NumViews(); ++i) {
    HandEyeProblem q = p;
    q.view_names.erase(q.view_names.begin() + i);
    q.b.erase(q.b.begin() + i);
    q.corners.erase(q.corners.begin() + i);
    const auto e = solve(q);
    LeaveOneOutView v;
    v.view = p.view_names[i];
    if (!e) {
      v.rms_px = v.rms_mm = NAN;
      out.per_view.push_back(v);
      continue;
    }
    const ViewResiduals r = ViewErrors(p, i, *e);
    double vp = 0, vm = 0;
    for (size_t k = 0; k < r.px.size(); ++k) {
      vp += r.px[k] * r.px[k];
      vm += r.mm[k] * r.mm[k];
    }
    sp += vp;
    sm += vm;
    n += static_cast<int>(r.px.size());
    v.rms_px = std::sqrt(vp / std::max<size_t>(1, r.px.size()));
    v.rms_mm = std::sqrt(vm / std::max<size_t>(1, r.px.size()));
    out.per_view.push_back(v);
  }
  out.rms_px = n ? std::sqrt(sp / n) : NAN;
  out.rms_mm = n ? std::sqrt(sm / n) : NAN;
  return out;
}

HandEyeReport SolveHandEye(const HandEyeProblem& p, const HandEyeOptions& options) {
  options.Check();
  HandEyeReport rep;
  if (p.NumViews() < 3) {
    rep.message = "at least 3 views with marker corners are needed, got " + std::to_string(p.NumViews());
    return rep;
  }
  const auto cm = CameraFromMarkerPnP(p);
  std::optional<HandEyeEstimate> start;
  const bool dof4 = IsFourAxisMotion(p);
  if (dof4) {
    start = ClosedFormDof4(p, cm);
    rep.closed_form = "dof4_linear";
  }
  if (!start) {
    start = ClosedFormDof6(p, cm);
    rep.closed_form = "dof6_kronecker";
  }
  if (!start) {
    rep.message = "no closed-form start: too few views with a marker pose";
    return rep;
  }
  HandEyeOptions o = options;
  const std::string closed_form = rep.closed_form;  // the start that ran (the 6-DOF one when the 4-axis one failed)
  rep = RefineHandEye(p, *start, o);
  rep.closed_form = closed_form;
  if (!rep.success || !options.leave_one_out) return rep;
  HandEyeOptions lo = options;
  lo.compute_covariance = false;
  lo.leave_one_out = false;
  const HandEyeEstimate full = rep.estimate;
  rep.loo = LeaveOneOutResiduals(p, [&](const HandEyeProblem& q) -> std::optional<HandEyeEstimate> {
    const HandEyeReport r = RefineHandEye(q, full, lo);
    if (!r.success) return std::nullopt;
    return r.estimate;
  });
  return rep;
}

std::vector<std::string> OpenCvMethods() {
  return {"TSAI", "PARK", "HORAUD", "ANDREFF", "DANIILIDIS", "SHAH", "LI"};
}

std::optional<HandEyeEstimate> SolveOpenCv(const HandEyeProblem& p, const std::string& method,
                                           const std::vector<std::optional<Eigen::Isometry3d>>& cm) {
  auto to_cv = [](const Eigen::Isometry3d& t, std::vector<cv::Mat>* rs, std::vector<cv::Mat>* ts) {
    cv::Mat r(3, 3, CV_64F), v(3, 1, CV_64F);
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) r.at<double>(a, b) = t.linear()(a, b);
      v.at<double>(a) = t.translation()[a];
    }
    rs->push_back(r);
    ts->push_back(v);
  };
  auto from_cv = [](const cv::Mat& r, const cv::Mat& v) {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    for (int a = 0; a < 3; ++a) {
      for (int b = 0; b < 3; ++b) t.linear()(a, b) = r.at<double>(a, b);
      t.translation()[a] = v.at<double>(a);
    }
    return t;
  };
  std::vector<cv::Mat> rb, tb, rbi, tbi, ra, ta;
  std::vector<int> idx;
  for (int i = 0; i < p.NumViews(); ++i) {
    if (!cm[i]) continue;
    idx.push_back(i);
    to_cv(p.b[i], &rb, &tb);
    to_cv(p.b[i].inverse(), &rbi, &tbi);
    to_cv(*cm[i], &ra, &ta);
  }
  if (idx.size() < 3) return std::nullopt;
  HandEyeEstimate e;
  try {
    cv::Mat r1, t1, r2, t2;
    if (method == "SHAH" || method == "LI") {
      // A X = Z B with A = camera_from_marker_i, B = B_i: X = inverse(M), Z = inverse(C).
      cv::calibrateRobotWorldHandEye(ra, ta, rb, tb, r1, t1, r2, t2,
                                     method == "SHAH" ? cv::CALIB_ROBOT_WORLD_HAND_EYE_SHAH
                                                      : cv::CALIB_ROBOT_WORLD_HAND_EYE_LI);
      e.m = from_cv(r1, t1).inverse();
      e.c = from_cv(r2, t2).inverse();
    } else {
      cv::HandEyeCalibrationMethod m;
      if (method == "TSAI") m = cv::CALIB_HAND_EYE_TSAI;
      else if (method == "PARK") m = cv::CALIB_HAND_EYE_PARK;
      else if (method == "HORAUD") m = cv::CALIB_HAND_EYE_HORAUD;
      else if (method == "ANDREFF") m = cv::CALIB_HAND_EYE_ANDREFF;
      else if (method == "DANIILIDIS") m = cv::CALIB_HAND_EYE_DANIILIDIS;
      else throw InputError("unknown OpenCV hand-eye method \"" + method + "\"");
      // calibrateHandEye's "gripper2base" is inverse(B_i) in our notation; its answer is C.
      cv::calibrateHandEye(rbi, tbi, ra, ta, r1, t1, m);
      e.c = from_cv(r1, t1);
      if (!e.c.matrix().allFinite()) return std::nullopt;
      std::vector<Eigen::Matrix3d> rs;
      Eigen::Vector3d tsum = Eigen::Vector3d::Zero();
      for (int i : idx) {
        const Eigen::Isometry3d mi = p.b[i].inverse() * e.c * *cm[i];
        rs.push_back(mi.linear());
        tsum += mi.translation();
      }
      const auto rm = RobustRotationMean(rs, 180);
      if (!rm) return std::nullopt;
      e.m.linear() = *rm;
      e.m.translation() = tsum / static_cast<double>(idx.size());
    }
  } catch (const cv::Exception&) {
    return std::nullopt;
  }
  if (!e.c.matrix().allFinite() || !e.m.matrix().allFinite()) return std::nullopt;
  // Rotation matrices from OpenCV can be slightly off SO(3); project.
  e.c.linear() = NearestRotation(e.c.linear());
  e.m.linear() = NearestRotation(e.m.linear());
  return e;
}

}  // namespace grasp::calib
