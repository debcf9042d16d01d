#include <grasp/calibrate/calibration_plan.h>

#include <cmath>

#include <Eigen/Eigenvalues>
#include <nlopt.h>

#include <grasp/core/io_util.h>

namespace grasp::calibrate {
using namespace kinematics;

namespace {

// Perturbs C and M along tangent coordinate k (0-2 C rotation about the base axes, 3-5 C translation, 6-8 M
// rotation about the flange axes, 9-11 M translation) by h.
HandEyeEstimate Perturb(const HandEyeEstimate& e, int k, double h) {
  HandEyeEstimate out = e;
  const Eigen::Vector3d axis = Eigen::Vector3d::Unit(k % 3);
  if (k < 3)
    out.camera_pose.linear() = Eigen::AngleAxisd(h, axis).toRotationMatrix() * e.camera_pose.linear();
  else if (k < 6)
    out.camera_pose.translation() += h * axis;
  else if (k < 9)
    out.marker_pose.linear() = Eigen::AngleAxisd(h, axis).toRotationMatrix() * e.marker_pose.linear();
  else
    out.marker_pose.translation() += h * axis;
  return out;
}

// Predicted pixels of every corner for the arm pose b (base_from_flange); false when not all are usable.
bool Predict(const HandEyeProblem& p, const HandEyeEstimate& e, const Eigen::Isometry3d& b, int margin,
             Eigen::VectorXd* px) {
  const Eigen::Isometry3d cm = e.camera_pose.inverse() * b * e.marker_pose;
  const std::vector<int> ids = p.marker.CornerIds();
  px->resize(2 * ids.size());
  const Eigen::Vector3d mid =
      cm * Eigen::Vector3d(p.marker.cols * p.marker.square_m / 2, p.marker.rows * p.marker.square_m / 2, 0);
  if (mid.z() <= 0 || cm.linear().col(2).dot(mid.normalized()) < 0.5) return false;
  for (size_t i = 0; i < ids.size(); ++i) {
    const Eigen::Vector3d pc = cm * p.marker.CornerInMarker(ids[i]);
    if (pc.z() < 0.05) return false;
    const Eigen::Vector2d u = p.camera.Project(pc);
    if (u.x() < margin || u.y() < margin || u.x() > p.camera.intrinsics.width - margin ||
        u.y() > p.camera.intrinsics.height - margin)
      return false;
    px->segment<2>(2 * i) = u;
  }
  return true;
}

// Information of one view (free coordinates only), residuals in units of sigma.
bool ViewInformation(const HandEyeProblem& p, const HandEyeEstimate& e, const Eigen::Isometry3d& b,
                     const std::vector<int>& free, double sigma, int margin, Eigen::MatrixXd* info) {
  Eigen::VectorXd base;
  if (!Predict(p, e, b, margin, &base)) return false;
  Eigen::MatrixXd j(base.size(), free.size());
  const double h = 1e-6;
  for (size_t c = 0; c < free.size(); ++c) {
    Eigen::VectorXd plus, minus;
    Predict(p, Perturb(e, free[c], h), b, -100000, &plus);
    Predict(p, Perturb(e, free[c], -h), b, -100000, &minus);
    j.col(c) = (plus - minus) / (2 * h * sigma);
  }
  *info = j.transpose() * j;
  return true;
}

// Translations scaled by 0.1 m, as in the observability analysis.
Eigen::MatrixXd Scaled(const Eigen::MatrixXd& info, const std::vector<int>& free) {
  Eigen::VectorXd s(free.size());
  for (size_t i = 0; i < free.size(); ++i) s[i] = (free[i] % 6) >= 3 ? 0.1 : 1.0;
  return s.asDiagonal() * info * s.asDiagonal();
}

double LogDet(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  double s = 0;
  for (int i = 0; i < es.eigenvalues().size(); ++i) s += std::log(std::max(es.eigenvalues()[i], 1e-300));
  return s;
}

double MinEigen(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(m);
  return es.eigenvalues()[0];
}

struct SearchContext {
  const HandEyeProblem* p;
  const HandEyeEstimate* e;
  const DobotGeometry* arm;
  const std::vector<int>* free;
  const Eigen::MatrixXd* info;
  double sigma;
  int margin;
};

double Objective(unsigned n, const double* x, double* grad, void* data) {
  (void)n;
  (void)grad;
  const auto& c = *static_cast<SearchContext*>(data);
  const DobotJoints q{x[0], x[1], x[2], x[3]};
  try {
    CheckJointLimits(q, *c.arm);
  } catch (const InputError&) {
    return -1e9;
  }
  Eigen::MatrixXd vi;
  if (!ViewInformation(*c.p, *c.e, BaseFromFlange(ForwardKinematics(q, *c.arm)), *c.free, c.sigma, c.margin, &vi))
    return -1e9;
  return LogDet(Scaled(*c.info + vi, *c.free));
}

}  // namespace

void PlanCalibrationOptions::Check() const {
  if (count < 1 || count > 100) throw InputError("calibrate plan: count must be in [1, 100]");
  if (max_evaluations < 20) throw InputError("calibrate plan: max_evaluations must be at least 20");
  if (!(corner_sigma_px > 0)) throw InputError("calibrate plan: corner_sigma_px must be positive");
}

CalibrationPlan PlanCalibration(const HandEyeProblem& p, const HandEyeEstimate& e, const DobotGeometry& arm,
                                const PlanCalibrationOptions& options) {
  options.Check();
  arm.Check();
  if (p.setup != HandEyeSetup::kEyeToHand)
    throw InputError("calibrate plan: only eye_to_hand recordings (camera fixed, marker on the Dobot) are planned");
  std::vector<int> free;
  for (int k = 0; k < 12; ++k)
    if (!(k == 11 && p.facts.marker_z_in_flange_m)) free.push_back(k);
  // The information the recorded views already hold.
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(free.size(), free.size());
  for (int i = 0; i < p.NumViews(); ++i) {
    Eigen::MatrixXd vi;
    if (ViewInformation(p, e, p.arm_poses[i], free, options.corner_sigma_px, -100000, &vi)) info += vi;
  }
  CalibrationPlan plan;
  plan.log_det_before = LogDet(Scaled(info, free));
  plan.min_eigenvalue_before = MinEigen(Scaled(info, free));
  const auto& l = arm.limits;
  const bool rel = l.j3_convention == J3Convention::kRelative;
  for (int k = 0; k < options.count; ++k) {
    SearchContext ctx{&p, &e, &arm, &free, &info, options.corner_sigma_px, options.margin_px};
    nlopt_opt opt = nlopt_create(NLOPT_GN_DIRECT_L, 4);
    // J3 bounds: absolute limits directly; a relative limit set is searched over the widest absolute box and
    // checked per point.
    const double lo[4] = {l.j1_min, l.j2_min, rel ? -90.0 : l.j3_min, l.j4_min};
    const double hi[4] = {l.j1_max, l.j2_max, rel ? 180.0 : l.j3_max, l.j4_max};
    nlopt_set_lower_bounds(opt, lo);
    nlopt_set_upper_bounds(opt, hi);
    nlopt_set_max_objective(opt, Objective, &ctx);
    nlopt_set_maxeval(opt, options.max_evaluations);
    double x[4] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2, (lo[3] + hi[3]) / 2};
    double best = -1e9;
    nlopt_optimize(opt, x, &best);
    nlopt_destroy(opt);
    if (!(best > -1e8))
      throw InputError("calibrate plan: no pose within the joint limits shows the whole marker to the camera");
    PlannedPose pp;
    pp.joints = {x[0], x[1], x[2], x[3]};
    pp.pose = ForwardKinematics(pp.joints, arm);
    Eigen::MatrixXd vi;
    ViewInformation(p, e, BaseFromFlange(pp.pose), free, options.corner_sigma_px, options.margin_px, &vi);
    info += vi;
    pp.log_det_after = LogDet(Scaled(info, free));
    pp.min_eigenvalue_after = MinEigen(Scaled(info, free));
    plan.poses.push_back(pp);
  }
  return plan;
}

}  // namespace grasp::calibrate
