// Forward and inverse kinematics of the Dobot Magician, a 4-axis arm: base yaw J1, rear arm J2, forearm J3 (kept
// level at the tool by a parallel linkage) and tool rotation J4.
//
// Geometry (community sources, ../shared/data/SOURCES.md; every value is configuration): the rear arm (L2 = 135 mm)
// turns about a horizontal axis at height `j2_axis_height_mm` above the base frame's origin; the forearm
// (L3 = 147 mm) hangs from the rear arm's end; the tool point sits `end_offset_x_mm` (60) further out horizontally
// and `end_offset_z_mm` (60) lower than the forearm's end, plus the tool's own offset (`tool_offset_*_mm`).
//
// Angle conventions (degrees at the interface, radians inside):
//   J1: yaw of the arm about the vertical, 0 along the base's +x, positive towards +y.
//   J2: rear arm from the vertical, positive leaning forward (away from the base).
//   J3 (firmware, "absolute"): forearm from the horizontal, positive pointing down. This is what the Dobot firmware
//       reports. J3 relative (URDF-style) = J3_absolute - J2.
//   J4: tool rotation relative to the forearm; the firmware's r = J1 + J4 is the tool's rotation in the base frame.
// Forward kinematics, tool point in the base frame (millimetres):
//   reach = L2 sin J2 + L3 cos J3 + end_offset_x + tool_offset_x
//   (x, y) = reach (cos J1, sin J1) + R(r) (tool_offset_x, tool_offset_y), with r = J1 + J4
//   z = j2_axis_height + L2 cos J2 - L3 sin J3 - end_offset_z - tool_offset_z
// Inverse kinematics picks the elbow-up solution (the only one the linkage allows).
#pragma once

#include <string>

namespace grasp::kinematics {

enum class J3Convention { kAbsolute, kRelative };

struct JointLimitsDeg {
  double j1_min = -125, j1_max = 125;
  double j2_min = -5, j2_max = 90;
  double j3_min = -15, j3_max = 70;  // in `j3_convention`
  double j4_min = -150, j4_max = 150;
  // magician_ros2's axis_limits.yaml, taken as limits on the firmware's absolute J3 (the driver checks the angles
  // the firmware reports). Change it when a limit set is in the relative convention.
  J3Convention j3_convention = J3Convention::kAbsolute;
};

struct DobotGeometry {
  double rear_arm_mm = 135.0;
  double forearm_mm = 147.0;
  double end_offset_x_mm = 60.0;
  double end_offset_z_mm = 60.0;
  double j2_axis_height_mm = 0.0;  // the firmware's z = 0 is taken at the J2 axis
  double tool_offset_x_mm = 0.0;   // tool point in the tool flange frame (x along the forearm's direction at J4 = 0)
  double tool_offset_y_mm = 0.0;
  double tool_offset_z_mm = 0.0;  // positive: further down
  JointLimitsDeg limits;
  void Check() const;  // throws grasp::InputError on nonsense (non-positive lengths, inverted limits)
};

struct DobotJoints {
  double j1_deg = 0, j2_deg = 0, j3_deg = 0, j4_deg = 0;  // J3 in the firmware's absolute convention
  double J3RelativeDeg() const { return j3_deg - j2_deg; }
  static DobotJoints FromRelative(double j1, double j2, double j3_relative, double j4) {
    return {j1, j2, j3_relative + j2, j4};
  }
};

struct DobotPose {
  double x_mm = 0, y_mm = 0, z_mm = 0;
  double r_deg = 0;  // tool rotation in the base frame, as the firmware reports it (J1 + J4)
};

// Throws grasp::InputError naming the joint, its value and the limit when the joints are outside the limits.
void CheckJointLimits(const DobotJoints& q, const DobotGeometry& g);
// Pure geometry; does not check limits.
DobotPose ForwardKinematics(const DobotJoints& q, const DobotGeometry& g);
// Throws grasp::InputError when the point is out of reach (saying how far) or the solution breaks a joint limit.
DobotJoints InverseKinematics(const DobotPose& p, const DobotGeometry& g);

}  // namespace grasp::kinematics
