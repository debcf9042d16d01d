#include <grasp/core/math.h>
#include <grasp/kinematics/grasp_to_joints.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>

namespace grasp::kinematics {
namespace {

constexpr double kTableZmm = -50.0;

// A camera 0.5 m above the Dobot's table (table at z = -50 mm), above the point (240, 0) mm of the base frame,
// looking straight down: camera x along the base's -y, camera y along the base's -x, camera z straight down.
Eigen::Isometry3d TopCamera(double tilt_deg = 0) {
  Eigen::Matrix3d R;
  R.col(0) = Eigen::Vector3d(0, -1, 0);
  R.col(1) = Eigen::Vector3d(-1, 0, 0);
  R.col(2) = Eigen::Vector3d(0, 0, -1);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(tilt_deg * kDeg, Eigen::Vector3d::UnitY()).toRotationMatrix() * R;
  T.translation() = Eigen::Vector3d(0.240, 0.0, 0.450);
  return T;
}

// A grasp given in the base frame (mm, unit vectors), expressed in the camera frame as a grasp source would.
GraspPoseInCamera FromBase(const Eigen::Isometry3d& base_from_camera, const Eigen::Vector3d& center_mm, double yaw_deg,
                           double opening_mm = 15,
                           const Eigen::Vector3d& approach_in_base = -Eigen::Vector3d::UnitZ()) {
  const Eigen::Isometry3d camera_from_base = base_from_camera.inverse();
  GraspPoseInCamera g;
  g.center_m = camera_from_base * (center_mm / 1000.0);
  g.closing_axis = camera_from_base.linear() * Eigen::Vector3d(std::cos(yaw_deg * kDeg), std::sin(yaw_deg * kDeg), 0);
  g.approach = camera_from_base.linear() * approach_in_base;
  g.opening_mm = opening_mm;
  return g;
}

PlanOptions TableOptions() {
  PlanOptions o;
  o.table_in_base = TableAtHeight(kTableZmm);
  return o;
}

bool HasCode(const GraspPlan& p, const std::string& code) {
  for (const auto& r : p.rejections)
    if (r.code == code) return true;
  return false;
}

std::string Codes(const GraspPlan& p) {
  std::string s;
  for (const auto& r : p.rejections) s += r.code + ": " + r.message + "\n";
  return s;
}

TEST(GraspToJoints, NominalGraspMapsIntoTheBaseFrameWithThreeWaypoints) {
  const Eigen::Isometry3d T = TopCamera();
  const Eigen::Vector3d c(230, 40, kTableZmm + 12);
  const GraspPlan p = PlanGrasp(FromBase(T, c, 30), T, TableOptions());
  ASSERT_TRUE(p.executable) << Codes(p);
  EXPECT_LT((p.center_in_base_mm - c).norm(), 1e-9);
  EXPECT_NEAR(p.approach_tilt_deg, 0, 1e-6);
  EXPECT_NEAR(p.closing_axis_tilt_deg, 0, 1e-6);
  ASSERT_EQ(p.waypoints.size(), 3u);
  const PlanOptions o = TableOptions();
  const char* names[] = {"pre_grasp", "grasp", "lift"};
  const char* grip[] = {"open", "close", "closed"};
  const double dz[] = {o.pre_grasp_height_mm, 0, o.lift_height_mm};
  for (int i = 0; i < 3; ++i) {
    const Waypoint& w = p.waypoints[i];
    EXPECT_EQ(w.name, names[i]);
    EXPECT_EQ(w.gripper, grip[i]);
    EXPECT_NEAR(w.pose.x_mm, c.x(), 1e-9);
    EXPECT_NEAR(w.pose.y_mm, c.y(), 1e-9);
    EXPECT_NEAR(w.pose.z_mm, c.z() + dz[i], 1e-9);
    // The joints reproduce the pose, and lie within the limits.
    const DobotPose fk = ForwardKinematics(w.joints, o.arm);
    EXPECT_NEAR(fk.x_mm, w.pose.x_mm, 1e-9);
    EXPECT_NEAR(fk.y_mm, w.pose.y_mm, 1e-9);
    EXPECT_NEAR(fk.z_mm, w.pose.z_mm, 1e-9);
    EXPECT_NEAR(WrapDeg(fk.r_deg - w.pose.r_deg), 0, 1e-9);
    EXPECT_NO_THROW(CheckJointLimits(w.joints, o.arm));
  }
  // r closes along the grasp's axis: 30 deg or its equivalent 210 = -150 deg; the chosen one keeps J4 nearer 0.
  EXPECT_NEAR(p.yaw_choices_deg[0], 30, 1e-9);
  EXPECT_NEAR(p.yaw_choices_deg[1], -150, 1e-9);
  EXPECT_EQ(p.yaw_choice, 0);
  EXPECT_NEAR(p.waypoints[1].pose.r_deg, 30, 1e-9);
  // Fingers: 12 mm above the table at the grasp point, the open jaws' lower faces at the same height.
  ASSERT_TRUE(p.fingers_above_table_mm.has_value());
  EXPECT_NEAR(*p.fingers_above_table_mm, 12, 1e-9);
  EXPECT_NEAR(p.side_margin_mm, (27.5 - 15) / 2 - 4, 1e-9);
}

TEST(GraspToJoints, PicksTheEquivalentToolAngleThatKeepsJ4InItsLimits) {
  const Eigen::Isometry3d T = TopCamera();
  // J1 is about 0 at (250, 0): a closing axis at 170 deg gives r = 170 (J4 = 170, beyond 150) or r = -10.
  GraspPlan p = PlanGrasp(FromBase(T, {250, 0, -40}, 170), T, TableOptions());
  ASSERT_TRUE(p.executable) << Codes(p);
  EXPECT_NEAR(p.waypoints[1].pose.r_deg, -10, 1e-9);
  EXPECT_NEAR(p.waypoints[1].joints.j4_deg, -10, 1e-9);
  // At (200, 150) J1 = 36.9 deg: an axis at -120 deg gives J4 = -156.9 (out) or 23.1 (in).
  p = PlanGrasp(FromBase(T, {200, 150, -40}, -120), T, TableOptions());
  ASSERT_TRUE(p.executable) << Codes(p);
  const double j1 = std::atan2(150.0, 200.0) / kDeg;
  EXPECT_NEAR(p.waypoints[1].pose.r_deg, 60, 1e-9);
  EXPECT_NEAR(p.waypoints[1].joints.j4_deg, 60 - j1, 1e-9);
  // With J4 limited to [-20, 20] neither angle of an axis at 90 deg works at J1 = 0 (J4 = 90 or -90).
  PlanOptions narrow = TableOptions();
  narrow.arm.limits.j4_min = -20;
  narrow.arm.limits.j4_max = 20;
  p = PlanGrasp(FromBase(T, {250, 0, -40}, 90), T, narrow);
  EXPECT_FALSE(p.executable);
  ASSERT_TRUE(HasCode(p, "unreachable")) << Codes(p);
  EXPECT_NE(p.rejections.back().message.find("J4"), std::string::npos) << Codes(p);
  EXPECT_TRUE(p.waypoints.empty());
}

TEST(GraspToJoints, RejectsWhatAFourAxisArmCannotExecute) {
  const Eigen::Isometry3d T = TopCamera();
  // Approach 20 deg from vertical (about the base's x axis): over the 10 deg allowed.
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitX()) * -Eigen::Vector3d::UnitZ();
  GraspPlan p = PlanGrasp(FromBase(T, {240, 0, -40}, 0, 15, tilted), T, TableOptions());
  EXPECT_FALSE(p.executable);
  EXPECT_TRUE(HasCode(p, "approach_not_vertical")) << Codes(p);
  EXPECT_NEAR(p.approach_tilt_deg, 20, 1e-9);
  // The same within a 25 deg allowance is executed vertically.
  PlanOptions loose = TableOptions();
  loose.max_approach_tilt_deg = 25;
  p = PlanGrasp(FromBase(T, {240, 0, -40}, 0, 15, tilted), T, loose);
  EXPECT_TRUE(p.executable) << Codes(p);
  // A closing axis 30 deg out of the horizontal.
  GraspPoseInCamera g = FromBase(T, {240, 0, -40}, 0);
  g.closing_axis = T.inverse().linear() * Eigen::Vector3d(std::cos(30 * kDeg), 0, std::sin(30 * kDeg));
  p = PlanGrasp(g, T, TableOptions());
  EXPECT_TRUE(HasCode(p, "closing_axis_not_horizontal")) << Codes(p);
  EXPECT_NEAR(p.closing_axis_tilt_deg, 30, 1e-9);
  // A vertical closing axis has no tool angle at all.
  g.closing_axis = T.inverse().linear() * Eigen::Vector3d::UnitZ();
  p = PlanGrasp(g, T, TableOptions());
  EXPECT_TRUE(HasCode(p, "no_yaw")) << Codes(p);
}

TEST(GraspToJoints, ChecksTheOpeningAgainstTheObjectInsteadOfCommandingIt) {
  const Eigen::Isometry3d T = TopCamera();
  // 27.5 mm stroke, 4 mm clearance a side: 19.5 mm objects fit, 20 mm ones do not.
  EXPECT_TRUE(PlanGrasp(FromBase(T, {240, 0, -40}, 0, 19.5), T, TableOptions()).executable);
  GraspPlan p = PlanGrasp(FromBase(T, {240, 0, -40}, 0, 20.0), T, TableOptions());
  EXPECT_FALSE(p.executable);
  EXPECT_TRUE(HasCode(p, "object_too_wide")) << Codes(p);
  EXPECT_NEAR(p.side_margin_mm, -0.25, 1e-9);
  p = PlanGrasp(FromBase(T, {240, 0, -40}, 0, 0.0), T, TableOptions());
  EXPECT_TRUE(HasCode(p, "no_object")) << Codes(p);
  // A wider gripper takes the 20 mm object.
  PlanOptions wide = TableOptions();
  wide.gripper.max_opening_m = 0.040;
  EXPECT_TRUE(PlanGrasp(FromBase(T, {240, 0, -40}, 0, 20.0), T, wide).executable);
}

TEST(GraspToJoints, FingersMustStayAboveTheTable) {
  const Eigen::Isometry3d T = TopCamera();
  // The fingertips close at the grasp point's height: 0.5 mm above the table is under the 1 mm clearance.
  GraspPlan p = PlanGrasp(FromBase(T, {240, 0, kTableZmm + 0.5}, 0), T, TableOptions());
  EXPECT_TRUE(HasCode(p, "fingers_below_table")) << Codes(p);
  EXPECT_NEAR(*p.fingers_above_table_mm, 0.5, 1e-9);
  p = PlanGrasp(FromBase(T, {240, 0, kTableZmm - 3}, 0), T, TableOptions());
  EXPECT_TRUE(HasCode(p, "fingers_below_table")) << Codes(p);
  // A table tilted by 8 deg about the base's y axis, rising towards +x: the outer corners of the finger on the +x
  // side, 13.75 + 10 mm out, are 23.75 sin 8 = 3.3 mm nearer the table than the centre.
  const Eigen::Vector3d n = Eigen::AngleAxisd(-8 * kDeg, Eigen::Vector3d::UnitY()) * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d on_table(0.240, 0, kTableZmm / 1000);
  PlanOptions tilted = TableOptions();
  tilted.table_in_base = Plane{n, -n.dot(on_table)};
  const Eigen::Vector3d c(240, 0, kTableZmm + 3);  // 3 mm above the table's point under the centre
  p = PlanGrasp(FromBase(T, c, 0), T, tilted);
  EXPECT_TRUE(HasCode(p, "fingers_below_table")) << Codes(p);
  // Exact: the lowest corner of the open fingers, plate corners included.
  const double reach = 27.5 / 2 + 10;
  const double expect = n.dot(Eigen::Vector3d(c.x() + reach, 7.5, c.z()) - on_table * 1000);
  EXPECT_NEAR(*p.fingers_above_table_mm, expect, 1e-9);
  EXPECT_LT(expect, 0);
  // Turned by 90 deg, the fingers lie along y, where the tilted table is level: the grasp is fine.
  p = PlanGrasp(FromBase(T, c, 90), T, tilted);
  EXPECT_TRUE(p.executable) << Codes(p);
}

TEST(GraspToJoints, UsesTheGraspsOwnMeasuredTableWhenNoneIsGiven) {
  const Eigen::Isometry3d T = TopCamera(4);
  GraspPoseInCamera g = FromBase(T, {240, 20, kTableZmm + 9}, 45);
  GraspPlan p = PlanGrasp(g, T, PlanOptions{});
  EXPECT_TRUE(HasCode(p, "table_unknown")) << Codes(p);
  EXPECT_FALSE(p.fingers_above_table_mm.has_value());
  // The table measured in the camera frame: the base's plane z = -50 mm mapped into the camera, normal flipped
  // (which way a plane's normal points must not matter).
  const Eigen::Isometry3d camera_from_base = T.inverse();
  const Eigen::Vector3d nc = camera_from_base.linear() * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d pc = camera_from_base * Eigen::Vector3d(0.3, -0.1, kTableZmm / 1000);
  g.table_in_camera = Plane{-nc, nc.dot(pc)};
  p = PlanGrasp(g, T, PlanOptions{});
  ASSERT_TRUE(p.executable) << Codes(p);
  EXPECT_NEAR(*p.fingers_above_table_mm, 9, 1e-9);
}

TEST(GraspToJoints, OutOfReachAndOutsideTheWorkspaceAreRejectedWithTheirReasons) {
  const Eigen::Isometry3d T = TopCamera();
  GraspPlan p = PlanGrasp(FromBase(T, {400, 0, -40}, 90), T, TableOptions());
  EXPECT_FALSE(p.executable);
  EXPECT_TRUE(HasCode(p, "outside_workspace")) << Codes(p);
  ASSERT_TRUE(HasCode(p, "unreachable")) << Codes(p);
  EXPECT_NE(Codes(p).find("out of reach"), std::string::npos) << Codes(p);
  // Close to the base: inside the arm's reach nowhere.
  p = PlanGrasp(FromBase(T, {60, 10, -40}, 90), T, TableOptions());
  EXPECT_TRUE(HasCode(p, "outside_workspace")) << Codes(p);
  // The grasp is in reach but the pre-grasp point 40 mm higher is not (reach shrinks going up): the vertical
  // path is checked, not only the grasp.
  PlanOptions big = TableOptions();
  big.workspace.radius_max_mm = 1000;
  const DobotPose at{338, 0, -45, 0};
  ASSERT_NO_THROW(InverseKinematics(at, big.arm));
  ASSERT_THROW(InverseKinematics({338, 0, -5, 0}, big.arm), InputError);
  p = PlanGrasp(FromBase(T, {338, 0, -45}, 90), T, big);
  EXPECT_TRUE(HasCode(p, "unreachable")) << Codes(p);
  EXPECT_FALSE(HasCode(p, "outside_workspace")) << Codes(p);
  // Without the rise it is reachable.
  big.pre_grasp_height_mm = big.lift_height_mm = 0;
  EXPECT_TRUE(PlanGrasp(FromBase(T, {338, 0, -45}, 90), T, big).executable);
}

TEST(GraspToJoints, EveryReasonIsReportedNotOnlyTheFirst) {
  const Eigen::Isometry3d T = TopCamera();
  const Eigen::Vector3d tilted = Eigen::AngleAxisd(30 * kDeg, Eigen::Vector3d::UnitX()) * -Eigen::Vector3d::UnitZ();
  const GraspPlan p = PlanGrasp(FromBase(T, {400, 0, kTableZmm - 5}, 0, 30, tilted), T, TableOptions());
  EXPECT_TRUE(HasCode(p, "approach_not_vertical"));
  EXPECT_TRUE(HasCode(p, "object_too_wide"));
  EXPECT_TRUE(HasCode(p, "fingers_below_table"));
  EXPECT_TRUE(HasCode(p, "outside_workspace"));
  EXPECT_TRUE(HasCode(p, "unreachable"));
  for (const auto& r : p.rejections) EXPECT_FALSE(r.message.empty()) << r.code;
}

TEST(GraspToJoints, ToolOffsetAndGripperMountingAngle) {
  const Eigen::Isometry3d T = TopCamera();
  PlanOptions o = TableOptions();
  o.arm.tool_offset_x_mm = 20;       // the fingertips 20 mm out along the flange's x
  o.gripper_closing_angle_deg = 90;  // the jaws close along the tool's y
  const Eigen::Vector3d c(250, 30, -40);
  const GraspPlan p = PlanGrasp(FromBase(T, c, 45), T, o);
  ASSERT_TRUE(p.executable) << Codes(p);
  // r = 45 - 90 = -45 (or 135); the tool point is the grasp point whatever the offset.
  EXPECT_NEAR(p.yaw_choices_deg[0], -45, 1e-9);
  for (const auto& w : p.waypoints) {
    const DobotPose fk = ForwardKinematics(w.joints, o.arm);
    EXPECT_NEAR(fk.x_mm, c.x(), 1e-9);
    EXPECT_NEAR(fk.y_mm, c.y(), 1e-9);
  }
}

TEST(GraspToJoints, BadInputIsAnError) {
  const Eigen::Isometry3d T = TopCamera();
  GraspPoseInCamera g = FromBase(T, {240, 0, -40}, 0);
  GraspPoseInCamera bad = g;
  bad.center_m.x() = std::nan("");
  EXPECT_THROW(PlanGrasp(bad, T, TableOptions()), InputError);
  bad = g;
  bad.approach.setZero();
  EXPECT_THROW(PlanGrasp(bad, T, TableOptions()), InputError);
  bad = g;
  bad.opening_mm = INFINITY;
  EXPECT_THROW(PlanGrasp(bad, T, TableOptions()), InputError);
  PlanOptions o = TableOptions();
  o.max_approach_tilt_deg = 95;
  EXPECT_THROW(PlanGrasp(g, T, o), InputError);
  o = TableOptions();
  o.workspace.radius_max_mm = 50;
  EXPECT_THROW(PlanGrasp(g, T, o), InputError);
  o = TableOptions();
  o.table_in_base = Plane{Eigen::Vector3d::UnitX(), 0};  // a wall is not a table
  EXPECT_THROW(PlanGrasp(g, T, o), InputError);
  o = TableOptions();
  o.path_step_mm = 0;
  EXPECT_THROW(PlanGrasp(g, T, o), InputError);
}

TEST(GraspToJoints, WrapDeg) {
  EXPECT_DOUBLE_EQ(WrapDeg(180), 180);
  EXPECT_DOUBLE_EQ(WrapDeg(-180), 180);
  EXPECT_DOUBLE_EQ(WrapDeg(190), -170);
  EXPECT_DOUBLE_EQ(WrapDeg(-540), 180);
  EXPECT_DOUBLE_EQ(WrapDeg(30), 30);
}

}  // namespace
}  // namespace grasp::kinematics
