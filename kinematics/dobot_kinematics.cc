#include <grasp/core/math.h>
#include <grasp/kinematics/dobot_kinematics.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <grasp/core/io_util.h>

namespace grasp::kinematics {

namespace {

std::string Fmt(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}
}  // namespace

void DobotGeometry::Check() const {
  if (!(rear_arm_mm > 0) || !(forearm_mm > 0)) throw InputError("dobot: rear_arm_mm and forearm_mm must be positive");
  const auto& l = limits;
  if (!(l.j1_min < l.j1_max && l.j2_min < l.j2_max && l.j3_min < l.j3_max && l.j4_min < l.j4_max))
    throw InputError("dobot: every joint limit needs min < max");
}

void CheckJointLimits(const DobotJoints& q, const DobotGeometry& g) {
  const auto& l = g.limits;
  const auto check = [](const char* name, double v, double lo, double hi) {
    if (!(v >= lo - 1e-9 && v <= hi + 1e-9))
      throw InputError(std::string("dobot: ") + name + " = " + Fmt(v) + " deg is outside its limits [" + Fmt(lo) +
                       ", " + Fmt(hi) + "]");
  };
  check("J1", q.j1_deg, l.j1_min, l.j1_max);
  check("J2", q.j2_deg, l.j2_min, l.j2_max);
  if (l.j3_convention == J3Convention::kAbsolute)
    check("J3 (absolute)", q.j3_deg, l.j3_min, l.j3_max);
  else
    check("J3 (relative, J3 - J2)", q.J3RelativeDeg(), l.j3_min, l.j3_max);
  check("J4", q.j4_deg, l.j4_min, l.j4_max);
  // The parallel linkage keeps the elbow above the line from the J2 axis to the wrist: J3 - J2 > -90 degrees.
  if (!(q.J3RelativeDeg() > -90))
    throw InputError("dobot: J3 - J2 = " + Fmt(q.J3RelativeDeg()) +
                     " deg folds the forearm above the rear arm (elbow down); the linkage does not allow it");
}

DobotPose ForwardKinematics(const DobotJoints& q, const DobotGeometry& g) {
  const double j1 = q.j1_deg * kDeg, j2 = q.j2_deg * kDeg, j3 = q.j3_deg * kDeg;
  const double r = (q.j1_deg + q.j4_deg) * kDeg;
  // Flange point (the forearm is kept level at the tool: the flange frame only yaws by r).
  const double reach = g.rear_arm_mm * std::sin(j2) + g.forearm_mm * std::cos(j3) + g.end_offset_x_mm;
  DobotPose p;
  p.x_mm = reach * std::cos(j1) + g.tool_offset_x_mm * std::cos(r) - g.tool_offset_y_mm * std::sin(r);
  p.y_mm = reach * std::sin(j1) + g.tool_offset_x_mm * std::sin(r) + g.tool_offset_y_mm * std::cos(r);
  p.z_mm = g.j2_axis_height_mm + g.rear_arm_mm * std::cos(j2) - g.forearm_mm * std::sin(j3) - g.end_offset_z_mm -
           g.tool_offset_z_mm;
  p.r_deg = q.j1_deg + q.j4_deg;
  return p;
}

DobotJoints InverseKinematics(const DobotPose& p, const DobotGeometry& g) {
  g.Check();
  const double r = p.r_deg * kDeg;
  // Flange point: remove the tool offset, which turns with r.
  const double fx = p.x_mm - (g.tool_offset_x_mm * std::cos(r) - g.tool_offset_y_mm * std::sin(r));
  const double fy = p.y_mm - (g.tool_offset_x_mm * std::sin(r) + g.tool_offset_y_mm * std::cos(r));
  const double horizontal = std::hypot(fx, fy);
  if (horizontal < 1e-9) throw InputError("dobot: target on the base's vertical axis: J1 is not determined there");
  const double j1 = std::atan2(fy, fx);
  // Planar two-link problem in the arm's vertical plane, from the J2 axis to the forearm's end.
  const double a = horizontal - g.end_offset_x_mm;
  const double b = p.z_mm + g.tool_offset_z_mm + g.end_offset_z_mm - g.j2_axis_height_mm;
  const double L2 = g.rear_arm_mm, L3 = g.forearm_mm;
  const double d = std::hypot(a, b);
  if (d > L2 + L3 || d < std::fabs(L2 - L3))
    throw InputError("dobot: target (" + Fmt(p.x_mm) + ", " + Fmt(p.y_mm) + ", " + Fmt(p.z_mm) +
                     ") mm is out of reach: the wrist would be " + Fmt(d) + " mm from the J2 axis, the arm spans " +
                     Fmt(std::fabs(L2 - L3)) + " to " + Fmt(L2 + L3) + " mm");
  const double phi = std::atan2(b, a);  // target direction from the horizontal
  const double alpha = std::acos(std::clamp((L2 * L2 + d * d - L3 * L3) / (2 * L2 * d), -1.0, 1.0));
  const double psi = phi + alpha;  // rear arm from the horizontal (elbow up)
  const double j2 = kPi / 2 - psi;
  const double ex = L2 * std::sin(j2), ez = L2 * std::cos(j2);
  const double j3 = std::atan2(-(b - ez), a - ex);
  DobotJoints q;
  q.j1_deg = j1 / kDeg;
  q.j2_deg = j2 / kDeg;
  q.j3_deg = j3 / kDeg;
  q.j4_deg = p.r_deg - q.j1_deg;
  // Bring J4 into (-180, 180].
  while (q.j4_deg > 180) q.j4_deg -= 360;
  while (q.j4_deg <= -180) q.j4_deg += 360;
  CheckJointLimits(q, g);
  return q;
}

}  // namespace grasp::kinematics
