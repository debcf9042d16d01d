// From a grasp pose in the camera frame to joint targets of a 4-axis arm (Dobot Magician), through an eye-to-hand
// calibration (`base_from_camera`, the camera fixed above the table).
//
// The grasp comes as a plain pose (any grasp source fits: a refiner, a person, a planner): the grasp point (the
// midpoint between the two contacts, where the jaws close), the closing axis, the approach direction and the
// contact separation. A 4-axis arm keeps its tool vertical and only turns it about the vertical, so:
//   1. the approach must lie within `max_approach_tilt_deg` of straight down in the base frame and the closing axis
//      within `max_closing_axis_tilt_deg` of horizontal; the tool then executes the grasp vertically, closing along
//      the closing axis's horizontal part;
//   2. the closing axis gives two equivalent tool angles (ψ and ψ + 180°, the gripper being symmetric); the one
//      that keeps J4 inside its limits (with the larger margin) along the whole motion is chosen;
//   3. the gripper is pneumatic (open fully, close until the jaws meet the object): its opening is checked against
//      the object (contact separation plus the clearance on both sides must fit the stroke), never commanded;
//   4. both fingers, open, at every waypoint, must stay above the table plane by `table_clearance_mm` and inside
//      the workspace; every waypoint and the straight vertical segments between them must be reachable (inverse
//      kinematics within the joint limits).
// Waypoints: pre-grasp (above the grasp, gripper open), grasp (close), lift (above the grasp, holding). Each is
// the tool point (x, y, z) in mm and r in degrees as the firmware reports them, and the joints J1..J4.
//
// Tool point convention: the arm's tool point (DobotGeometry's tool offset) is the point between the fingertips;
// the fingertips close at the grasp point's height, so at the grasp the tool point is the grasp point.
// A grasp that cannot be executed is never dropped: its plan says `executable = false` with every reason found.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <grasp/core/plane.h>
#include <grasp/kinematics/dobot_kinematics.h>
#include <grasp/core/gripper.h>

namespace grasp::kinematics {

// A grasp in the camera frame (OpenCV axes, metres).
struct GraspPoseInCamera {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();       // grasp point: midpoint of the contacts
  Eigen::Vector3d closing_axis = Eigen::Vector3d::UnitX();  // unit; the sign does not matter
  Eigen::Vector3d approach = Eigen::Vector3d::UnitZ();      // unit, pointing from the gripper towards the object
  double opening_mm = 0;                                    // contact separation: the object's width between the jaws
  // The table under the grasp as the grasp source measured it (e.g. the refiner's table plane; n.p + d = 0 in the
  // camera frame, metres); used when PlanOptions::table_in_base is not set. Its up side is the camera's side.
  std::optional<Plane> table_in_camera;
};

// The region the tool and the fingers may occupy, in the base frame (a cylinder sector about the base's axis).
struct Workspace {
  double radius_min_mm = 100;  // keep away from the arm's own base
  double radius_max_mm = 360;  // the Dobot Magician's reach (342 mm at J2 = 90 deg) plus the open fingers' extent
  double z_min_mm = -150;
  double z_max_mm = 200;
  void Check() const;
};

struct PlanOptions {
  DobotGeometry arm;
  GripperModel gripper;
  double max_approach_tilt_deg = 10.0;      // the approach's angle from straight down, at most
  double max_closing_axis_tilt_deg = 10.0;  // the closing axis's angle from horizontal, at most
  double pre_grasp_height_mm = 40.0;        // pre-grasp and lift: this far straight above the grasp point
  double lift_height_mm = 40.0;
  double table_clearance_mm = 1.0;  // the fingers' lowest corner at least this far above the table
  // The table in the base frame (metres; a calibration's table_plane_in_base, or TableAtHeight). Its up side is
  // +z. When unset, each grasp's own measured table (GraspPoseInCamera::table_in_camera) is used; a grasp with
  // neither is rejected (the fingers cannot be checked against the table).
  std::optional<Plane> table_in_base;
  // Angle of the gripper's closing axis from the tool's x axis (r = 0 closes along the base's x when J1 = 0).
  double gripper_closing_angle_deg = 0.0;
  double path_step_mm = 5.0;  // the vertical segments are checked for reach at this spacing
  Workspace workspace;
  void Check() const;  // throws InputError naming the option
};

struct Waypoint {
  std::string name;     // "pre_grasp", "grasp", "lift"
  std::string gripper;  // "open" (before and while descending), "close" (at the grasp), "closed" (holding)
  DobotPose pose;       // tool point, mm, and r, degrees (the firmware's r = J1 + J4)
  DobotJoints joints;   // J3 in the firmware's absolute convention
};

struct Rejection {
  std::string code;  // approach_not_vertical, closing_axis_not_horizontal, no_yaw, object_too_wide, no_object,
                     // table_unknown, fingers_below_table, outside_workspace, unreachable
  std::string message;
};

// What the planner decided for one grasp, with everything it measured on the way.
struct GraspPlan {
  bool executable = false;
  std::vector<Rejection> rejections;  // empty when executable
  Eigen::Vector3d center_in_base_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d approach_in_base = Eigen::Vector3d::Zero();
  Eigen::Vector3d closing_axis_in_base = Eigen::Vector3d::Zero();
  double approach_tilt_deg = 0;        // from straight down
  double closing_axis_tilt_deg = 0;    // from horizontal
  double yaw_choices_deg[2] = {0, 0};  // the two equivalent tool angles r, in (-180, 180]
  int yaw_choice = -1;                 // index into yaw_choices_deg, -1 when none works
  // Gripper: what the jaws must clear and what is left.
  double max_opening_mm = 0;
  double object_width_mm = 0;
  double side_margin_mm = 0;  // (stroke - width) / 2 - clearance: negative when the object does not fit
  // The fingers' lowest corner above the table, mm (unset when the table is unknown).
  std::optional<double> fingers_above_table_mm;
  std::vector<Waypoint> waypoints;  // pre_grasp, grasp, lift; empty unless executable
};

// Throws InputError for a malformed pose (non-finite numbers, zero-length axes) or options.
GraspPlan PlanGrasp(const GraspPoseInCamera& grasp, const Eigen::Isometry3d& base_from_camera, const PlanOptions& opt);

// r wrapped into (-180, 180].
double WrapDeg(double a);
// The horizontal plane z = z_mm of the base frame.
Plane TableAtHeight(double z_mm);

}  // namespace grasp::kinematics
