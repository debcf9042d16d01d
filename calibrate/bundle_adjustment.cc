#include <grasp/calibrate/bundle_adjustment.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <grasp/calibrate/hand_eye_costs.h>
#include <grasp/calibrate/rotations.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp::calibrate {

namespace {

std::string Fmt(double v, int prec = 4) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

}  // namespace

void CheckFactsFitSetup(const HandEyeProblem& p) {
  if (p.setup == HandEyeSetup::kEyeInHand && (p.facts.table_plane || !p.facts.touched_points.empty()))
    throw InputError("hand-eye: table-plane and touched-point facts are for eye_to_hand recordings");
  if (p.setup == HandEyeSetup::kEyeToHand && p.facts.camera_z_in_flange_m)
    throw InputError("hand-eye: camera_z_in_flange_m is a fact for eye_in_hand; eye_to_hand uses marker_z_in_flange_m");
  if (p.setup == HandEyeSetup::kEyeInHand && p.facts.marker_z_in_flange_m)
    throw InputError("hand-eye: marker_z_in_flange_m is a fact for eye_to_hand; eye_in_hand uses camera_z_in_flange_m");
}

BundleAdjustmentParameters::BundleAdjustmentParameters(const HandEyeEstimate& e, int num_views)
    : arm(num_views, std::array<double, 6>{0, 0, 0, 0, 0, 0}) {
  const Eigen::Quaterniond a(e.camera_pose.linear()), b(e.marker_pose.linear());
  std::copy(a.coeffs().data(), a.coeffs().data() + 4, qc);
  std::copy(b.coeffs().data(), b.coeffs().data() + 4, qm);
  for (int i = 0; i < 3; ++i) tc[i] = e.camera_pose.translation()[i], tm[i] = e.marker_pose.translation()[i];
}

HandEyeEstimate BundleAdjustmentParameters::Estimate() const {
  HandEyeEstimate e;
  e.camera_pose.linear() = Eigen::Quaterniond(qc[3], qc[0], qc[1], qc[2]).normalized().toRotationMatrix();
  e.marker_pose.linear() = Eigen::Quaterniond(qm[3], qm[0], qm[1], qm[2]).normalized().toRotationMatrix();
  e.camera_pose.translation() = Eigen::Vector3d(tc[0], tc[1], tc[2]);
  e.marker_pose.translation() = Eigen::Vector3d(tm[0], tm[1], tm[2]);
  return e;
}

BundleAdjustmentContents BuildHandEyeProblem(const HandEyeProblem& p, const HandEyeOptions& options, bool robust,
                                             BundleAdjustmentParameters* x, ceres::Problem* problem) {
  BundleAdjustmentContents out;
  const bool dof4 = IsFourAxisMotion(p);
  const bool inverse = p.setup == HandEyeSetup::kEyeInHand;
  ceres::LossFunction* loss = robust ? new ceres::HuberLoss(options.huber_sigmas) : nullptr;  // shared, owned
  for (int i = 0; i < p.NumViews(); ++i) {
    if (p.corners[i].size() == 0) continue;
    ++out.views;
    double* arm = x->arm[i].data();
    for (size_t k = 0; k < p.corners[i].size(); ++k) {
      problem->AddResidualBlock(
          costs::CornerReprojection::Create(p.marker.CornerInMarker(p.corners[i].ids[k]), p.arm_poses[i], &p.camera,
                                            p.corners[i].pixels[k], options.corner_sigma_px, inverse),
          loss, x->qc, x->tc, x->qm, x->tm, arm);
      ++out.corners;
    }
    if (options.model_arm_noise) {
      problem->AddResidualBlock(costs::ArmPrior::Create(options.arm_sigma_deg * kPi / 180, options.arm_sigma_mm * 1e-3),
                                nullptr, arm);
      // A 4-axis arm's pose only errs in its yaw and position.
      if (dof4) problem->SetManifold(arm, new ceres::SubsetManifold(6, {0, 1}));
      out.arm_blocks.push_back(arm);
    } else {
      problem->SetParameterBlockConstant(arm);
    }
  }
  if (out.views == 0) {
    delete loss;
    return out;
  }
  if (p.facts.table_plane) {
    const auto& tp = *p.facts.table_plane;
    const Eigen::Vector3d n = tp.plane_in_camera.normal;
    // Three points of the camera's plane around the optical axis, 0.1 m apart.
    const Eigen::Vector3d p0 = std::abs(n.z()) > 1e-6 ? Eigen::Vector3d(0, 0, -tp.plane_in_camera.offset_m / n.z())
                                                      : Eigen::Vector3d(-tp.plane_in_camera.offset_m * n);
    const Eigen::Vector3d u = n.unitOrthogonal(), v = n.cross(u);
    for (const Eigen::Vector3d& q : {p0, Eigen::Vector3d(p0 + 0.1 * u), Eigen::Vector3d(p0 + 0.1 * v)})
      problem->AddResidualBlock(costs::TablePointResidual::Create(q, tp.z_in_base_m, tp.sigma_m), nullptr, x->qc,
                                x->tc);
    out.fixed.push_back("table plane at z = " + Fmt(tp.z_in_base_m) + " m in the base, seen by the camera");
  }
  for (const auto& t : p.facts.touched_points)
    problem->AddResidualBlock(costs::TouchedPointResidual::Create(t.p_in_camera, t.p_in_base, t.sigma_m), nullptr,
                              x->qc, x->tc);
  if (!p.facts.touched_points.empty())
    out.fixed.push_back(std::to_string(p.facts.touched_points.size()) + " touched point(s)");
  problem->SetManifold(x->qc, new ceres::EigenQuaternionManifold);
  problem->SetManifold(x->qm, new ceres::EigenQuaternionManifold);
  if (FixesMarkerZ(p)) {
    problem->SetManifold(x->tm, new ceres::SubsetManifold(3, {2}));
    out.fixed.push_back("marker z on the flange = " + Fmt(*p.facts.marker_z_in_flange_m) + " m (given)");
  }
  if (FixesCameraZ(p)) {
    problem->SetManifold(x->tc, new ceres::SubsetManifold(3, {2}));
    out.fixed.push_back("camera z on the flange = " + Fmt(*p.facts.camera_z_in_flange_m) + " m (given)");
  }
  return out;
}

ceres::Solver::Summary SolveBundleAdjustment(const HandEyeOptions& options, ceres::Problem* problem) {
  ceres::Solver::Summary summary;
  ceres::Solve(options.solver_options, problem, &summary);
  return summary;
}

ReprojectionRms ComputeReprojectionRms(const HandEyeProblem& p, const HandEyeEstimate& e) {
  double sum_px = 0, sum_mm = 0;
  int cnt = 0;
  for (int i = 0; i < p.NumViews(); ++i) {
    const ViewResiduals vr = ViewErrors(p, i, e);
    for (size_t k = 0; k < vr.px.size(); ++k) {
      sum_px += vr.px[k] * vr.px[k];
      if (std::isfinite(vr.mm[k])) sum_mm += vr.mm[k] * vr.mm[k];
      ++cnt;
    }
  }
  ReprojectionRms out;
  out.px = cnt ? std::sqrt(sum_px / cnt) : 0;
  out.mm = cnt ? std::sqrt(sum_mm / cnt) : 0;
  return out;
}

std::vector<ParameterName> FreeParameterNames(const HandEyeProblem& p) {
  std::vector<ParameterName> all = TangentNames(p.setup), names;
  for (int i = 0; i < 12; ++i) {
    if (FixesCameraZ(p) && i == 5) continue;
    if (FixesMarkerZ(p) && i == 11) continue;
    names.push_back(all[i]);
  }
  return names;
}

Eigen::MatrixXd MarginalInformation(const HandEyeProblem& p, BundleAdjustmentParameters* x,
                                    const std::vector<double*>& arm_blocks, ceres::Problem* plain) {
  // The Jacobian in tangent coordinates at the solution.
  ceres::Problem::EvaluateOptions eo;
  ceres::CRSMatrix crs;
  double cost = 0;
  eo.parameter_blocks = {x->qc, x->tc, x->qm, x->tm};
  for (double* a : arm_blocks) eo.parameter_blocks.push_back(a);
  plain->Evaluate(eo, &cost, nullptr, nullptr, &crs);
  Eigen::MatrixXd jac = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jac(r, crs.cols[k]) = crs.values[k];
  // The arm's corrections are nuisance parameters: marginalise them out (Schur complement).
  const int nm = 12 - (FixesCameraZ(p) ? 1 : 0) - (FixesMarkerZ(p) ? 1 : 0);
  const Eigen::MatrixXd h = jac.transpose() * jac;
  Eigen::MatrixXd info = h.topLeftCorner(nm, nm);
  const int nv = static_cast<int>(h.cols()) - nm;
  if (nv > 0) {
    const Eigen::MatrixXd hvv = h.bottomRightCorner(nv, nv), hmv = h.topRightCorner(nm, nv);
    info -= hmv * hvv.ldlt().solve(hmv.transpose());
  }
  return info;
}

std::string UnobservableMessage(const HandEyeProblem& p, const Observability& observability) {
  std::string words;
  for (const auto& w : observability.unobservable) words += (words.empty() ? "" : "; ") + w;
  std::string message = "the recording does not determine the calibration: " + words;
  if (p.setup == HandEyeSetup::kEyeToHand && IsFourAxisMotion(p) && !p.facts.Any())
    message +=
        ". A 4-axis arm only turns the marker about the vertical: give the marker's measured height on the flange "
        "(facts.marker_z_in_flange_m), a table plane seen by the camera, or a touched point";
  else if (p.setup == HandEyeSetup::kEyeInHand && IsFourAxisMotion(p) && !p.facts.Any())
    message += ". Give the camera's measured height on the flange (facts.camera_z_in_flange_m)";
  else
    message += ". Record poses that turn and move the marker along more directions";
  return message;
}

std::map<std::string, double> CovarianceStddev(const HandEyeProblem& p, const HandEyeOptions& options,
                                               const BundleAdjustmentParameters& x, int corners, int free_parameters,
                                               double final_cost, ceres::Problem* problem) {
  std::map<std::string, double> stddev;
  ceres::Covariance cov(options.covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  const double* ps[4] = {x.qc, x.tc, x.qm, x.tm};
  for (const double* a : ps) blocks.emplace_back(a, a);
  if (!cov.Compute(blocks, problem)) return stddev;
  // A posteriori variance factor: the residuals were scaled by the assumed sigma.
  const int dof = 2 * corners - free_parameters;
  const double s2 = dof > 0 ? 2 * final_cost / dof : 1.0;
  const char* ax[3] = {"x", "y", "z"};
  const std::string cn = CameraPoseName(p.setup), mn = MarkerPoseName(p.setup);
  auto rot = [&](const double* q, const std::string& name) {
    double m[9];
    cov.GetCovarianceMatrixInTangentSpace({q}, m);
    // Ceres' quaternion tangent delta turns by 2 |delta|.
    for (int i = 0; i < 3; ++i) stddev[name + ".r" + ax[i] + "_deg"] = 2 * std::sqrt(s2 * m[4 * i]) * kDegPerRad;
  };
  auto trans = [&](const double* t, const std::string& name, bool z_fixed) {
    const int dim = z_fixed ? 2 : 3;
    std::vector<double> m(dim * dim);
    cov.GetCovarianceMatrixInTangentSpace({t}, m.data());
    for (int i = 0; i < dim; ++i) stddev[name + ".t" + ax[i] + "_m"] = std::sqrt(s2 * m[(dim + 1) * i]);
  };
  rot(x.qc, cn);
  trans(x.tc, cn, FixesCameraZ(p));
  rot(x.qm, mn);
  trans(x.tm, mn, FixesMarkerZ(p));
  return stddev;
}

HandEyeReport RefineHandEye(const HandEyeProblem& p, const HandEyeEstimate& start, const HandEyeOptions& options) {
  options.Check();
  HandEyeReport rep;
  rep.start = start;
  CheckFactsFitSetup(p);
  // Set-up.
  BundleAdjustmentParameters x(ApplyHeightFact(p, start), p.NumViews());
  ceres::Problem problem;
  const BundleAdjustmentContents contents = BuildHandEyeProblem(p, options, true, &x, &problem);
  if (contents.views == 0) {
    rep.message = "no view has marker corners";
    return rep;
  }
  // Solve.
  const ceres::Solver::Summary summary = SolveBundleAdjustment(options, &problem);
  rep.initial_cost = summary.initial_cost;
  rep.final_cost = summary.final_cost;
  rep.iterations = static_cast<int>(summary.iterations.size());
  rep.views_used = contents.views;
  rep.corners_used = contents.corners;
  rep.estimate = x.Estimate();
  if (summary.termination_type == ceres::FAILURE || !rep.estimate.camera_pose.matrix().allFinite()) {
    rep.message = "the bundle adjustment failed: " + summary.message;
    return rep;
  }
  const ReprojectionRms rms = ComputeReprojectionRms(p, rep.estimate);
  rep.rms_px = rms.px;
  rep.rms_mm = rms.mm;
  // Observability: the information matrix at the solution, of the problem without the robust loss.
  ceres::Problem plain;
  const BundleAdjustmentContents plain_contents = BuildHandEyeProblem(p, options, false, &x, &plain);
  const std::vector<ParameterName> names = FreeParameterNames(p);
  const InformationAnalysis ia = AnalyseInformationMatrix(MarginalInformation(p, &x, plain_contents.arm_blocks, &plain),
                                                          names, options.observability);
  rep.observability = ia.observability;
  rep.observability.fixed = plain_contents.fixed;
  if (!rep.observability.observable) {
    rep.message = UnobservableMessage(p, rep.observability);
    return rep;
  }
  rep.success = true;
  // Covariance.
  if (options.compute_covariance)
    rep.stddev =
        CovarianceStddev(p, options, x, contents.corners, static_cast<int>(names.size()), summary.final_cost, &problem);
  return rep;
}

}  // namespace grasp::calibrate
