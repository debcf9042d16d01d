#include <grasp/core/math.h>
#include <grasp/kinematics/grasp_to_joints.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include <grasp/core/io_util.h>

namespace grasp::kinematics {

namespace {

std::string Fmt(double v, int digits = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string FmtPoint(const Eigen::Vector3d& p) {
  return "(" + Fmt(p.x()) + ", " + Fmt(p.y()) + ", " + Fmt(p.z()) + ")";
}

bool Finite(const Eigen::Vector3d& v) { return v.allFinite(); }

Eigen::Vector3d UnitOrThrow(const Eigen::Vector3d& v, const char* name) {
  const double n = v.norm();
  if (!Finite(v) || !(n > 1e-9)) throw InputError(std::string("grasp pose: ") + name + " is not a usable direction");
  return v / n;
}

// The corners of both fingers' lower faces, open, for the tool point `tcp_mm` and the horizontal closing direction
// `u` (base frame): each finger spans [stroke/2, stroke/2 + finger width] along +-u and +-plate/2 across.
std::vector<Eigen::Vector3d> FingerCorners(const Eigen::Vector3d& tcp_mm, const Eigen::Vector3d& u,
                                           const GripperModel& g) {
  const Eigen::Vector3d v = Eigen::Vector3d::UnitZ().cross(u).normalized();
  const double inner = 0.5 * g.max_opening_m * 1000, outer = inner + g.finger_width_m * 1000;
  const double half_plate = 0.5 * g.plate_size_m * 1000;
  std::vector<Eigen::Vector3d> c;
  for (double side : {-1.0, 1.0})
    for (double along : {inner, outer})
      for (double across : {-half_plate, half_plate}) c.push_back(tcp_mm + side * along * u + across * v);
  return c;
}

}  // namespace

Plane TableAtHeight(double z_mm) { return Plane{Eigen::Vector3d::UnitZ(), -z_mm / 1000.0}; }

double WrapDeg(double a) {
  a = std::fmod(a, 360.0);
  if (a > 180) a -= 360;
  if (a <= -180) a += 360;
  return a;
}

void Workspace::Check() const {
  if (!(radius_min_mm >= 0 && radius_max_mm > radius_min_mm))
    throw InputError("workspace: need 0 <= radius_min_mm < radius_max_mm (got " + Fmt(radius_min_mm) + ", " +
                     Fmt(radius_max_mm) + ")");
  if (!(z_max_mm > z_min_mm))
    throw InputError("workspace: need z_min_mm < z_max_mm (got " + Fmt(z_min_mm) + ", " + Fmt(z_max_mm) + ")");
}

void PlanOptions::Check() const {
  arm.Check();
  gripper.Check();
  workspace.Check();
  if (!(max_approach_tilt_deg >= 0 && max_approach_tilt_deg < 90))
    throw InputError("plan: max_approach_tilt_deg must be in [0, 90) (got " + Fmt(max_approach_tilt_deg) + ")");
  if (!(max_closing_axis_tilt_deg >= 0 && max_closing_axis_tilt_deg < 90))
    throw InputError("plan: max_closing_axis_tilt_deg must be in [0, 90) (got " + Fmt(max_closing_axis_tilt_deg) + ")");
  if (!(pre_grasp_height_mm >= 0) || !(lift_height_mm >= 0))
    throw InputError("plan: pre_grasp_height_mm and lift_height_mm must be >= 0");
  if (!std::isfinite(table_clearance_mm)) throw InputError("plan: table_clearance_mm must be finite");
  if (table_in_base &&
      (!table_in_base->normal.allFinite() || !std::isfinite(table_in_base->offset_m) ||
       std::fabs(table_in_base->normal.norm() - 1) > 1e-6 || std::fabs(table_in_base->normal.z()) < 0.5))
    throw InputError("plan: the table plane in the base frame needs a finite unit normal within 60 deg of vertical");
  if (!std::isfinite(gripper_closing_angle_deg)) throw InputError("plan: gripper_closing_angle_deg must be finite");
  if (!(path_step_mm > 0)) throw InputError("plan: path_step_mm must be positive");
}

GraspPlan PlanGrasp(const GraspPoseInCamera& grasp, const Eigen::Isometry3d& base_from_camera, const PlanOptions& opt) {
  opt.Check();
  if (!Finite(grasp.center_m)) throw InputError("grasp pose: center_m is not finite");
  if (!std::isfinite(grasp.opening_mm)) throw InputError("grasp pose: opening_mm is not finite");
  if (!base_from_camera.matrix().allFinite()) throw InputError("calibration: base_from_camera is not finite");
  const Eigen::Vector3d closing = UnitOrThrow(grasp.closing_axis, "closing_axis");
  const Eigen::Vector3d approach = UnitOrThrow(grasp.approach, "approach");

  GraspPlan plan;
  const auto reject = [&](const std::string& code, const std::string& msg) { plan.rejections.push_back({code, msg}); };
  const Eigen::Matrix3d R = base_from_camera.linear();
  plan.center_in_base_mm = (base_from_camera * grasp.center_m) * 1000.0;
  plan.approach_in_base = R * approach;
  plan.closing_axis_in_base = R * closing;

  // 1. A 4-axis arm: tool vertical, turning about the vertical only.
  plan.approach_tilt_deg = std::acos(std::clamp(-plan.approach_in_base.z(), -1.0, 1.0)) / kDeg;
  plan.closing_axis_tilt_deg = std::asin(std::min(1.0, std::fabs(plan.closing_axis_in_base.z()))) / kDeg;
  if (plan.approach_tilt_deg > opt.max_approach_tilt_deg)
    reject("approach_not_vertical", "the approach is " + Fmt(plan.approach_tilt_deg) +
                                        " deg from straight down in the base frame; a 4-axis arm executes at most " +
                                        Fmt(opt.max_approach_tilt_deg) + " deg (max_approach_tilt_deg)");
  if (plan.closing_axis_tilt_deg > opt.max_closing_axis_tilt_deg)
    reject("closing_axis_not_horizontal", "the closing axis is " + Fmt(plan.closing_axis_tilt_deg) +
                                              " deg from horizontal; at most " + Fmt(opt.max_closing_axis_tilt_deg) +
                                              " deg (max_closing_axis_tilt_deg)");
  Eigen::Vector3d u(plan.closing_axis_in_base.x(), plan.closing_axis_in_base.y(), 0);
  const bool have_yaw = u.norm() > 1e-6;
  if (!have_yaw) {
    reject("no_yaw", "the closing axis is vertical: no tool angle closes along it");
    u = Eigen::Vector3d::UnitX();  // only for the remaining checks' geometry
  }
  u.normalize();

  // 2. The two equivalent tool angles.
  const double psi = std::atan2(u.y(), u.x()) / kDeg;
  plan.yaw_choices_deg[0] = WrapDeg(psi - opt.gripper_closing_angle_deg);
  plan.yaw_choices_deg[1] = WrapDeg(plan.yaw_choices_deg[0] + 180.0);

  // 3. The pneumatic gripper: its stroke must clear the object on both sides.
  const GripperModel& g = opt.gripper;
  plan.max_opening_mm = g.max_opening_m * 1000;
  plan.object_width_mm = grasp.opening_mm;
  plan.side_margin_mm = 0.5 * (plan.max_opening_mm - grasp.opening_mm) - g.clearance_m * 1000;
  if (!(grasp.opening_mm > 0))
    reject("no_object", "the contact separation is " + Fmt(grasp.opening_mm) + " mm: nothing between the jaws");
  else if (plan.side_margin_mm < 0)
    reject("object_too_wide", "the object is " + Fmt(grasp.opening_mm) +
                                  " mm wide between the contacts; the gripper opens " + Fmt(plan.max_opening_mm) +
                                  " mm and wants " + Fmt(g.clearance_m * 1000) + " mm clearance a side");

  // Waypoints of the tool point.
  const Eigen::Vector3d c = plan.center_in_base_mm;
  const Eigen::Vector3d pre = c + Eigen::Vector3d(0, 0, opt.pre_grasp_height_mm);
  const Eigen::Vector3d lift = c + Eigen::Vector3d(0, 0, opt.lift_height_mm);

  // 4a. The table: fingers (open, lowest at the grasp) above it. Base frame, metres, normal up.
  std::optional<Plane> table;
  if (opt.table_in_base) {
    table = *opt.table_in_base;
    if (table->normal.z() < 0) table = Plane{-table->normal, -table->offset_m};
  } else if (grasp.table_in_camera) {
    Plane t = *grasp.table_in_camera;
    const double n = t.normal.norm();
    if (!t.normal.allFinite() || !std::isfinite(t.offset_m) || !(n > 1e-9))
      throw InputError("grasp pose: the measured table plane is not usable");
    t.normal /= n;
    t.offset_m /= n;
    if (t.offset_m < 0) t = Plane{-t.normal, -t.offset_m};  // the camera (origin) on the up side
    const Eigen::Vector3d nb = R * t.normal;
    // n_b . p_b + d_b = 0 with p_b = R p + t: d_b = d - n_b . t.
    table = Plane{nb, t.offset_m - nb.dot(base_from_camera.translation())};
  }
  const std::vector<Eigen::Vector3d> corners = FingerCorners(c, u, g);
  if (!table) {
    reject("table_unknown",
           "no table plane (neither one in the base frame nor one measured with the grasp): the "
           "fingers cannot be checked against it");
  } else {
    double lowest = INFINITY;
    for (const auto& p : corners) lowest = std::min(lowest, 1000.0 * table->SignedDistance(p / 1000.0));
    plan.fingers_above_table_mm = lowest;
    if (lowest < opt.table_clearance_mm)
      reject("fingers_below_table", "a finger's lowest corner would be " + Fmt(lowest) +
                                        " mm above the table (at least " + Fmt(opt.table_clearance_mm) +
                                        " mm wanted: table_clearance_mm)");
  }

  // 4b. The workspace: the tool point and the fingers at every waypoint.
  const Workspace& w = opt.workspace;
  std::string outside;
  const auto check_in = [&](const Eigen::Vector3d& p, const std::string& what) {
    if (!outside.empty()) return;
    const double r = std::hypot(p.x(), p.y());
    std::string why;
    if (r < w.radius_min_mm)
      why = Fmt(r) + " mm from the base's axis (at least " + Fmt(w.radius_min_mm) + ")";
    else if (r > w.radius_max_mm)
      why = Fmt(r) + " mm from the base's axis (at most " + Fmt(w.radius_max_mm) + ")";
    else if (p.z() < w.z_min_mm)
      why = "z = " + Fmt(p.z()) + " mm (at least " + Fmt(w.z_min_mm) + ")";
    else if (p.z() > w.z_max_mm)
      why = "z = " + Fmt(p.z()) + " mm (at most " + Fmt(w.z_max_mm) + ")";
    if (!why.empty()) outside = what + " at " + FmtPoint(p) + " mm is outside the workspace: " + why;
  };
  for (const auto& [name, tcp] :
       {std::pair<std::string, Eigen::Vector3d>{"pre_grasp", pre}, {"grasp", c}, {"lift", lift}}) {
    check_in(tcp, "the tool point at " + name);
    for (const auto& p : FingerCorners(tcp, u, g)) check_in(p, "a finger at " + name);
  }
  if (!outside.empty()) reject("outside_workspace", outside);

  // 4c. Reach: each tool angle in turn, every waypoint and the vertical segment between them.
  if (have_yaw) {
    const double top = std::max(opt.pre_grasp_height_mm, opt.lift_height_mm);
    std::vector<double> heights;  // above the grasp point
    const int steps = static_cast<int>(std::ceil(top / opt.path_step_mm));
    for (int i = 0; i <= steps; ++i) heights.push_back(std::min(top, i * opt.path_step_mm));
    std::string errors[2];
    double margin[2] = {-1, -1};
    std::vector<Waypoint> found[2];
    for (int k = 0; k < 2; ++k) {
      const double r = plan.yaw_choices_deg[k];
      try {
        for (double h : heights) {
          try {
            InverseKinematics({c.x(), c.y(), c.z() + h, r}, opt.arm);
          } catch (const InputError& e) {
            throw InputError(
                (h == 0 ? std::string("at the grasp: ") : "on the way up, " + Fmt(h) + " mm above the grasp: ") +
                e.what());
          }
        }
        const auto make = [&](const std::string& name, const std::string& grip, const Eigen::Vector3d& p) {
          Waypoint wp;
          wp.name = name;
          wp.gripper = grip;
          wp.pose = {p.x(), p.y(), p.z(), r};
          wp.joints = InverseKinematics(wp.pose, opt.arm);
          return wp;
        };
        found[k] = {make("pre_grasp", "open", pre), make("grasp", "close", c), make("lift", "closed", lift)};
        const auto& L = opt.arm.limits;
        margin[k] = INFINITY;
        for (const auto& wp : found[k])
          margin[k] = std::min({margin[k], wp.joints.j4_deg - L.j4_min, L.j4_max - wp.joints.j4_deg});
        margin[k] = std::max(margin[k], 0.0);  // within the limits' tolerance: reachable
      } catch (const InputError& e) {
        errors[k] = e.what();
      }
    }
    if (margin[0] < 0 && margin[1] < 0) {
      if (errors[0] == errors[1])
        reject("unreachable", errors[0]);
      else
        reject("unreachable", "with r = " + Fmt(plan.yaw_choices_deg[0]) + " deg: " + errors[0] +
                                  "; with r = " + Fmt(plan.yaw_choices_deg[1]) + " deg: " + errors[1]);
    } else {
      plan.yaw_choice = margin[1] > margin[0] ? 1 : 0;
      if (plan.rejections.empty()) plan.waypoints = found[plan.yaw_choice];
    }
  }
  plan.executable = plan.rejections.empty();
  if (!plan.executable) plan.waypoints.clear();
  return plan;
}

}  // namespace grasp::kinematics
