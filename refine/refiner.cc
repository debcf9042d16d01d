#include <grasp/refine/refiner.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/refine/refine_internal.h>

namespace grasp::refine {

using namespace detail;

void RefineOptions::Check() const {
  gripper.Check("refine gripper");
  if (!(friction_mu > 0)) throw InputError("refine: friction_mu must be positive");
  if (!(sigma_center_px > 0 && sigma_angle_deg > 0 && sigma_opening_frac > 0))
    throw InputError("refine: the input's sigmas must be positive");
  if (!(restarts >= 0 && restarts <= 100)) throw InputError("refine: restarts must be in [0, 100]");
  if (centre_along_face && !(face_reach_m >= 0 && face_reach_m <= 1))
    throw InputError("refine: face_reach_m must be in [0, 1] m");
  if (!(global_box_sigmas > 0) || global_evaluations < 0 || max_iterations < 1 || edge_samples < 1)
    throw InputError("refine: search box, evaluations, iterations and samples must be positive");
  if (gripper.max_opening_m <= 2 * gripper.clearance_m)
    throw InputError("refine gripper: max_opening_m must exceed twice clearance_m");
  height_map.Check();
  if (grasp_set) set.Check();
}

RefinedGrasp MeasureInput(const PreparedScene& scene, const GraspRect& input, const RefineOptions& opt) {
  opt.Check();
  RefinedGrasp out;
  out.rect = input;
  const auto lifted = LiftRect(scene, input);
  if (!lifted || !scene.map->Contains((*lifted)[0], (*lifted)[1], 0.02)) {
    out.report.infeasible_reason = "the rectangle's centre is outside the image or the table's height map";
    return out;
  }
  double x[4] = {(*lifted)[0], (*lifted)[1], (*lifted)[2], (*lifted)[3]};
  CloseOntoObject(*scene.map, opt, x);
  Describe(scene, opt, x, &out);
  out.rect = input;
  return out;
}

namespace detail {

// Acceptance: a refinement that ends without force closure replaces the input only when it is still a feasible
// grasp and the input, measured as it stands (start: its closing line onto the object's extent), is no better;
// otherwise the input is returned as it stands, with its verdict and the solver's report, so that refinement never
// trades a good grasp for a doubtful one. On approximate geometry (a range image through nominal intrinsics) only a
// verified grasp may replace one.
void Accept(const PreparedScene& scene, const RefineOptions& opt, const GraspRect& input, const double* start,
            RefinedGrasp* out) {
  out->report.refined = true;
  if (!out->quality.force_closure) {
    RefinedGrasp kept = *out;
    Describe(scene, opt, start, &kept);
    kept.rect = input;
    kept.report.refined = false;
    if (kept.quality.force_closure || !out->report.feasible || scene.approximate) *out = kept;
  }
}

// A grasp of the set polished by the local solve: the residuals with their prior at the set's grasp, its
// uncertainty the input's at the grasp's own depth (so that the polish depends on the set's grasp alone, not on the
// candidate that led there), within one sigma of it. The set's grasp itself where the polish leaves force closure.
void FromGraspSet(const PreparedScene& scene, const RefineOptions& opt, const GraspSetMember& m, RefinedGrasp* out) {
  const HeightMap& map = *scene.map;
  double y[4] = {m.x[0], m.x[1], m.x[2], m.x[3]};
  const double z = map.TableToCamera(Eigen::Vector3d(y[0], y[1], map.Height(y[0], y[1]))).z();
  const double m_per_px = z / std::min(scene.intrinsics.fx, scene.intrinsics.fy);
  const double sigma_c = opt.sigma_center_px * m_per_px, sigma_phi = opt.sigma_angle_deg * kDeg;
  const double sigma_s = std::max(opt.sigma_opening_frac * y[3], 0.003);
  GraspProblem polish(&map, opt, m.x, sigma_c, sigma_phi, sigma_s);
  SearchBox box = {{y[0] - sigma_c, y[1] - sigma_c, y[2] - sigma_phi, kMinHalfOpeningM},
                   {y[0] + sigma_c, y[1] + sigma_c, y[2] + sigma_phi, MaxHalfOpening(opt)}};
  const RefineReport before = out->report;
  const double at_set = polish.Evaluate(m.x).Total();
  out->report.cost_global = at_set;
  LocalSolve(polish, opt, box, y, &out->report);
  Describe(scene, opt, y, out);
  if (!out->quality.force_closure) {
    out->report = before;
    out->report.cost_global = out->report.cost_final = at_set;
    Describe(scene, opt, m.x, out);
  }
  out->report.grasp_set = true;
}

}  // namespace detail

RefinedGrasp Refine(const PreparedScene& scene, const GraspRect& input, const RefineOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  opt.Check();
  RefinedGrasp out;
  out.rect = input;
  const HeightMap& map = *scene.map;
  const auto lifted = LiftRect(scene, input);
  if (!lifted) {
    out.report.infeasible_reason = "the rectangle's centre is outside the image or has no depth";
    return out;
  }
  double x[4] = {(*lifted)[0], (*lifted)[1], (*lifted)[2], (*lifted)[3]};
  if (!map.Contains(x[0], x[1], 0.02)) {
    out.report.infeasible_reason = "the rectangle's centre lies outside the table's height map";
    return out;
  }
  // Metres per pixel at the candidate, for the pixel-valued uncertainty.
  const double z_c =
      scene.z_filled.at<float>(static_cast<int>(std::lround(input.y)), static_cast<int>(std::lround(input.x)));
  const double m_per_px = z_c / std::min(scene.intrinsics.fx, scene.intrinsics.fy);
  const double sigma_c = opt.sigma_center_px * m_per_px;
  const double sigma_phi = opt.sigma_angle_deg * kPi / 180;
  const double sigma_s = std::max(opt.sigma_opening_frac * x[3], 0.003);
  const double s_max = MaxHalfOpening(opt);
  const double prior_x[4] = {x[0], x[1], x[2], std::clamp(x[3], kMinHalfOpeningM, s_max)};
  const double reach = JawReach(opt);
  CloseOntoObject(map, opt, x);
  const double start[4] = {x[0], x[1], x[2], x[3]};  // the input as measured: its closing line, the object's extent
  const double k = opt.global_box_sigmas;
  SearchBox box = {{x[0] - k * sigma_c, x[1] - k * sigma_c, x[2] - std::min(k * sigma_phi, kPi / 2), kMinHalfOpeningM},
                   {x[0] + k * sigma_c, x[1] + k * sigma_c, x[2] + std::min(k * sigma_phi, kPi / 2), s_max}};
  double* lo = box.lo;
  double* hi = box.hi;
  for (int i = 0; i < 2; ++i) {  // stay on the map
    lo[i] = std::max(lo[i], i == 0 ? map.x0 + 0.01 : map.y0 + 0.01);
    hi[i] =
        std::min(hi[i], i == 0 ? map.x0 + (map.cols - 1) * map.res - 0.01 : map.y0 + (map.rows - 1) * map.res - 0.01);
    if (lo[i] > hi[i]) lo[i] = hi[i] = std::clamp(x[i], hi[i], lo[i]);
    x[i] = std::clamp(x[i], lo[i], hi[i]);
  }
  GraspProblem problem(&map, opt, prior_x, sigma_c, sigma_phi, sigma_s);
  out.report.cost_initial = problem.Evaluate(x).Total();
  if (opt.grasp_set && scene.grasp_set) {
    const double radius = opt.set.neighbourhood_sigmas * sigma_c;
    const double angle = std::min(opt.set.neighbourhood_sigmas * sigma_phi, kPi / 2);
    if (const auto m = scene.grasp_set->BestNear(scene, opt, start, radius, angle)) {
      FromGraspSet(scene, opt, *m, &out);
      Accept(scene, opt, input, start, &out);
      out.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      return out;
    }
  }

  std::vector<Evaluated> evaluated;
  GlobalStep(problem, map, opt, box, reach, x, &out.report, &evaluated);
  const double first_start[4] = {x[0], x[1], x[2], x[3]};
  LocalSolve(problem, opt, box, x, &out.report);
  bool described = false;  // whether `out` describes x (Describe is not repeated for the same point)
  if (opt.restarts > 0) {
    Restart(scene, problem, opt, box, first_start, sigma_c, sigma_phi, std::move(evaluated), x, &out);
    described = true;
  }
  if (opt.centre_along_face) {
    double centred[4] = {x[0], x[1], x[2], x[3]};
    if (CentreAlongFace(scene, opt, opt.face_reach_m, centred)) {
      // Polish where it landed: the same residuals with the prior moved there, so the local solve settles the
      // contacts and the angle without pulling the grasp back along the face.
      GraspProblem polish(&map, opt, centred, sigma_c, sigma_phi, sigma_s);
      SearchBox around = box;
      for (int i = 0; i < 2; ++i) {
        around.lo[i] = std::min(around.lo[i], centred[i]);
        around.hi[i] = std::max(around.hi[i], centred[i]);
      }
      RefineReport polished = out.report;
      LocalSolve(polish, opt, around, centred, &polished);
      Describe(scene, opt, centred, &out);
      described = out.quality.force_closure;
      if (out.quality.force_closure) {
        std::copy(centred, centred + 4, x);
        out.report.iterations += polished.iterations;
        out.report.converged = polished.converged;
        out.report.centred_along_face = true;
      }
    }
  }
  if (!described) Describe(scene, opt, x, &out);
  Accept(scene, opt, input, start, &out);
  out.report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace grasp::refine
