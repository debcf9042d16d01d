#include <grasp/kinematics/dobot_kinematics.h>

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>

namespace grasp::kinematics {
namespace {

void ExpectPose(const DobotPose& p, double x, double y, double z, double r, double tol = 1e-9) {
  EXPECT_NEAR(p.x_mm, x, tol);
  EXPECT_NEAR(p.y_mm, y, tol);
  EXPECT_NEAR(p.z_mm, z, tol);
  EXPECT_NEAR(p.r_deg, r, tol);
}

TEST(DobotKinematics, ReferencePosesWorkedOutByHand) {
  const DobotGeometry g;
  // Rear arm vertical, forearm level: reach 147 + 60, height 135 - 60.
  ExpectPose(ForwardKinematics({0, 0, 0, 0}, g), 207, 0, 75, 0);
  // Rear arm level forward: reach 135 + 147 + 60, height -60.
  ExpectPose(ForwardKinematics({0, 90, 0, 0}, g), 342, 0, -60, 0);
  // Forearm straight down: reach 60, height 135 - 147 - 60.
  ExpectPose(ForwardKinematics({0, 0, 90, 0}, g), 60, 0, -72, 0);
  // J1 = 90, J2 = 30, J3 = 45, J4 = 10: reach 67.5 + 147 / sqrt2 + 60, height 135 cos30 - 147 / sqrt2 - 60.
  const double reach = 67.5 + 147 / std::sqrt(2.0) + 60;
  const double z = 135 * std::sqrt(3.0) / 2 - 147 / std::sqrt(2.0) - 60;
  ExpectPose(ForwardKinematics({90, 30, 45, 10}, g), 0, reach, z, 100);
  // A 59.7 mm tool offset along the flange's x, turned by r = J1 + J4 = 90: it adds along +y.
  DobotGeometry tool = g;
  tool.tool_offset_x_mm = 59.7;
  ExpectPose(ForwardKinematics({0, 0, 0, 0}, tool), 266.7, 0, 75, 0);
  ExpectPose(ForwardKinematics({0, 0, 0, 90}, tool), 207, 59.7, 75, 90);
}

TEST(DobotKinematics, InverseRoundTripOverTheWorkspace) {
  DobotGeometry g;
  g.tool_offset_x_mm = 59.7;
  g.tool_offset_y_mm = 3.0;
  g.tool_offset_z_mm = 12.0;
  g.j2_axis_height_mm = 8.0;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  int tested = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto& l = g.limits;
    DobotJoints q{l.j1_min + (l.j1_max - l.j1_min) * u(rng), l.j2_min + (l.j2_max - l.j2_min) * u(rng),
                  l.j3_min + (l.j3_max - l.j3_min) * u(rng), l.j4_min + (l.j4_max - l.j4_min) * u(rng)};
    if (q.J3RelativeDeg() <= -89) continue;  // elbow down: not a Dobot configuration
    const DobotPose p = ForwardKinematics(q, g);
    const DobotJoints back = InverseKinematics(p, g);
    const DobotPose p2 = ForwardKinematics(back, g);
    ExpectPose(p2, p.x_mm, p.y_mm, p.z_mm, p.r_deg, 1e-9);
    EXPECT_NEAR(back.j1_deg, q.j1_deg, 1e-7);
    EXPECT_NEAR(back.j2_deg, q.j2_deg, 1e-7);
    EXPECT_NEAR(back.j3_deg, q.j3_deg, 1e-7);
    EXPECT_NEAR(back.j4_deg, q.j4_deg, 1e-7);
    ++tested;
  }
  EXPECT_GT(tested, 1900);
}

TEST(DobotKinematics, ConventionsForJ3) {
  const DobotJoints q = DobotJoints::FromRelative(10, 40, -25, 0);
  EXPECT_DOUBLE_EQ(q.j3_deg, 15);
  EXPECT_DOUBLE_EQ(q.J3RelativeDeg(), -25);
  DobotGeometry g;
  EXPECT_NO_THROW(CheckJointLimits(q, g));  // absolute 15 is within [-15, 70]
  g.limits.j3_convention = J3Convention::kRelative;
  g.limits.j3_min = -20;
  try {
    CheckJointLimits(q, g);  // relative -25 is below -20
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("J3 (relative"), std::string::npos) << e.what();
  }
}

TEST(DobotKinematics, UnreachableAndLimitViolationsAreErrors) {
  const DobotGeometry g;
  try {
    InverseKinematics({500, 0, 0, 0}, g);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of reach"), std::string::npos) << e.what();
  }
  EXPECT_THROW(InverseKinematics({0, 0, 0, 0}, g), InputError);  // on the base axis
  // Behind the base: J1 = 180 is beyond +-125.
  try {
    InverseKinematics({-200, 0, 0, 0}, g);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("J1"), std::string::npos) << e.what();
  }
  // Reachable by the links only with the rear arm leaning back past -5 degrees.
  const DobotPose p = ForwardKinematics({0, -30, 20, 0}, g);
  try {
    InverseKinematics(p, g);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("J2"), std::string::npos) << e.what();
  }
  // The tool's rotation beyond its limit.
  EXPECT_THROW(InverseKinematics({200, 0, 0, 170}, g), InputError);
  DobotGeometry bad = g;
  bad.forearm_mm = 0;
  EXPECT_THROW(bad.Check(), InputError);
}

}  // namespace
}  // namespace grasp::kinematics
