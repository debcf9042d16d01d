// The refiner's problem evaluated at a grasp, and what follows from a grasp (refine_internal.h, refiner.h).
#include <grasp/refine/refiner.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/refine/refine_internal.h>

namespace grasp::refine {

using namespace detail;

GraspQuality EvaluateGrasp(const PreparedScene& scene, const double* x, const RefineOptions& opt) {
  return detail::EvaluateGrasp(scene, x, opt, false);
}

namespace detail {

GraspQuality EvaluateGrasp(const PreparedScene& scene, const double* x, const RefineOptions& opt, bool contacts_first) {
  const HeightMap& m = *scene.map;
  GraspQuality q;
  const double ux = std::cos(x[2]), uy = std::sin(x[2]);
  double worst_angle = 0, worst_edge = 0;
  bool faces_out = true;
  for (double side : {1.0, -1.0}) {
    const AntipodalResidual contact(&m, side, opt.friction_mu, kSigmaSin, kSigmaCone, opt.normal_window_m,
                                    opt.normal_samples);
    double sin_a, cos_a;
    contact.Angles(x, &sin_a, &cos_a);
    faces_out = faces_out && cos_a > 0;
    worst_angle = std::max(worst_angle, cos_a > 0 ? std::asin(std::min(1.0, std::fabs(sin_a))) : kPi / 2);
    const JawEdgeResidual edge(&m, side, opt.gripper.plate_size_m, opt.edge_samples, 1.0, 1.0);
    double r[2];
    edge(x, r);  // with unit scale and weight r[0] is the jaw's softmin distance itself
    worst_edge = std::max(worst_edge, std::fabs(r[0]));
  }
  q.antipodal_angle_deg = worst_angle * 180 / kPi;
  q.edge_distance_mm = worst_edge * 1000;
  const bool contacts_hold = faces_out && worst_angle < std::atan(opt.friction_mu) && worst_edge < 0.0015;
  if (contacts_first && !contacts_hold) {
    q.clearance_mm = std::numeric_limits<double>::quiet_NaN();  // not measured: the contacts already fail
    return q;
  }
  // Smallest margin under the fingers' path (same samples as the clearance residual).
  const double top = m.Height(x[0], x[1]);
  const double zg = opt.gripper.GraspHeight(top);
  double margin = 1e9;
  for (double side : {1.0, -1.0}) {
    const double sx = side * ux, sy = side * uy, vx = -sy, vy = sx;
    const double outer = 0.5 * opt.gripper.max_opening_m + opt.gripper.finger_width_m;
    for (int j = 0; j < 12; ++j) {
      const double d = x[3] + 0.0008 + (outer - x[3] - 0.0008) * j / 11.0;
      for (int k = 0; k < 5; ++k) {
        const double t = opt.gripper.plate_size_m * (k / 4.0 - 0.5);
        margin = std::min(margin, zg - m.Height(x[0] + d * sx + t * vx, x[1] + d * sy + t * vy));
      }
    }
  }
  q.clearance_mm = margin * 1000;
  q.force_closure = contacts_hold && margin >= 0;
  return q;
}

// Whether an object extent along the closing line fits between the open jaws with the clearance on both sides.
bool ExtentFits(const std::pair<double, double>& ext, const RefineOptions& opt) {
  return ext.second - ext.first + 2 * opt.gripper.clearance_m <= opt.gripper.max_opening_m;
}

bool FitsBetweenJaws(const HeightMap& map, const RefineOptions& opt, const double* x) {
  const auto ext = ObjectExtent(map, x[0], x[1], x[2], JawReach(opt));
  return ext && ExtentFits(*ext, opt);
}

// Closes the jaws along x's line: the half opening becomes the object's extent there and the centre its middle
// (the contacts' midpoint), when the line meets an object; the half opening is kept within the gripper's range.
void CloseOntoObject(const HeightMap& map, const RefineOptions& opt, double* x) {
  const double s_max = MaxHalfOpening(opt);
  const double reach = JawReach(opt);
  if (const auto ext = ObjectExtent(map, x[0], x[1], x[2], std::max(reach, 2 * x[3]))) {
    const double mid = 0.5 * (ext->second + ext->first);
    x[0] += mid * std::cos(x[2]);
    x[1] += mid * std::sin(x[2]);
    x[3] = 0.5 * (ext->second - ext->first);
  }
  x[3] = std::clamp(x[3], kMinHalfOpeningM, s_max);
}

// Everything that follows from a table-frame grasp x: feasibility, quality, the 3-D grasp and the rectangle.
void Describe(const PreparedScene& scene, const RefineOptions& opt, const double* x, RefinedGrasp* out) {
  std::copy(x, x + 4, out->table_params);
  const HeightMap& map = *scene.map;
  out->report.feasible = false;
  out->report.infeasible_reason.clear();

  const double ux = std::cos(x[2]), uy = std::sin(x[2]);
  const double top = map.Height(x[0], x[1]);
  const double zg = opt.gripper.GraspHeight(top);
  const Eigen::Vector3d c_t(x[0], x[1], zg);
  const Eigen::Vector3d u_t(ux, uy, 0);
  // The contacts are where each plate touches (t* along it), not necessarily in the plates' middles: on a cylinder
  // met off its axis the touching points are both off by the same amount, and their midpoint is the axis.
  const Eigen::Vector3d v_t(-uy, ux, 0);
  const double t1 = JawEdgeResidual(&map, 1, opt.gripper.plate_size_m, opt.edge_samples, 1, 1).ContactOffset(x);
  const double t2 = JawEdgeResidual(&map, -1, opt.gripper.plate_size_m, opt.edge_samples, 1, 1).ContactOffset(x);
  const Eigen::Vector3d p1 = c_t + x[3] * u_t + t1 * v_t, p2 = c_t - x[3] * u_t + t2 * v_t;
  // Feasibility: the object's extent along the final closing line must fit between the open jaws.
  const Eigen::Vector3d mid_line = 0.5 * (p1 + p2);  // the contacts' line, which the jaws close along
  const auto ext = ObjectExtent(map, mid_line.x(), mid_line.y(), x[2], 0.2);
  char buf[200];
  if (!ext) {
    out->report.infeasible_reason = "no object between the jaws";
  } else {
    const double width = ext->second - ext->first;
    if (ext->second >= 0.2 || ext->first <= -0.2 || !ExtentFits(*ext, opt)) {
      std::snprintf(buf, sizeof buf,
                    "the object is %.1f mm wide along the closing axis; the gripper opens %.1f mm (with %.1f mm "
                    "clearance a side)",
                    width * 1000, opt.gripper.max_opening_m * 1000, opt.gripper.clearance_m * 1000);
      out->report.infeasible_reason = buf;
    } else {
      out->report.feasible = true;
    }
  }
  out->quality = EvaluateGrasp(scene, x, opt);
  out->quality.force_closure = out->quality.force_closure && out->report.feasible;

  // 3-D grasp in the camera frame.
  Grasp3D& g = out->grasp3d;
  g.contact1_m = map.TableToCamera(p1);
  g.contact2_m = map.TableToCamera(p2);
  g.center_m = 0.5 * (g.contact1_m + g.contact2_m);
  g.closing_axis = (map.camera_from_table.linear() * u_t).normalized();
  g.approach = (map.camera_from_table.linear() * Eigen::Vector3d(0, 0, -1)).normalized();
  g.opening_mm = 2 * x[3] * 1000;
  g.approach_depth_mm = (top - zg) * 1000;
  g.grasp_height_mm = zg * 1000;

  // Refined rectangle: the centre seen at the object's top, the opening the gripper uses (contacts plus clearance).
  const auto project = [&](const Eigen::Vector3d& p_t) { return scene.intrinsics.Project(map.TableToCamera(p_t)); };
  const Eigen::Vector3d mid = 0.5 * (p1 + p2);
  const Eigen::Vector3d top_c(mid.x(), mid.y(), top);
  const double half_open = x[3] + opt.gripper.clearance_m;
  const Eigen::Vector2d pc = project(top_c), pa = project(top_c + half_open * u_t),
                        pb = project(top_c - half_open * u_t);
  const Eigen::Vector2d d = pa - pb;
  out->rect.x = pc.x();
  out->rect.y = pc.y();
  out->rect.theta = WrapAngle(std::atan2(-d.y(), d.x()));
  out->rect.w = d.norm();
  // h: the gripper's plate as seen at the object's top (the rectangle is the gripper's footprint).
  const Eigen::Vector3d v_top(-uy, ux, 0);
  out->rect.h = (project(top_c + 0.5 * opt.gripper.plate_size_m * v_top) -
                 project(top_c - 0.5 * opt.gripper.plate_size_m * v_top))
                    .norm();
}

}  // namespace detail

}  // namespace grasp::refine
