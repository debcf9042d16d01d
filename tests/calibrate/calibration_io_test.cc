#include <grasp/calibrate/calibration_io.h>

#include <fstream>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include "tests/test_util.h"

namespace grasp::calibrate {
using namespace kinematics;
namespace {

Eigen::Isometry3d SomePose(double yaw, Eigen::Vector3d t) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  p.translation() = t;
  return p;
}

TEST(CalibrationIo, RoundTripEyeToHand) {
  HandEyeCalibration c;
  c.setup = HandEyeSetup::kEyeToHand;
  c.base_from_camera = SomePose(0.3, {0.25, -0.02, 0.55});
  c.flange_from_marker = SomePose(0.0, {0.01, 0.0, -0.03});
  c.intrinsics = Intrinsics::RealSenseD435();
  c.distortion = {0.1, -0.2, 0.001, 0.002, 0.05};
  c.table_plane_in_base = Plane{Eigen::Vector3d(0, 0, 1), 0.08};
  c.stddev["base_from_camera.tz_m"] = 0.0004;
  c.rms_px = 0.31;
  c.loo = LeaveOneOut{0.35, 0.2, {{"000", 0.3, 0.1}}};
  c.observability.fixed = {"marker z on the flange = -0.030 m"};
  c.arm.kind = ArmKind::kDobotMagician;
  c.arm.dobot = DobotGeometry{};
  c.arm.dobot->tool_offset_z_mm = 12;
  test::TempDir dir;
  SaveCalibration(c, dir / "c.json");
  const HandEyeCalibration r = LoadCalibration(dir / "c.json");
  EXPECT_EQ(r.setup, HandEyeSetup::kEyeToHand);
  EXPECT_TRUE(r.base_from_camera.isApprox(c.base_from_camera, 1e-12));
  EXPECT_TRUE(r.flange_from_marker.isApprox(c.flange_from_marker, 1e-12));
  EXPECT_DOUBLE_EQ(r.intrinsics.fx, c.intrinsics.fx);
  EXPECT_EQ(r.intrinsics.width, 640);
  EXPECT_DOUBLE_EQ(r.distortion[4], 0.05);
  ASSERT_TRUE(r.table_plane_in_base);
  EXPECT_DOUBLE_EQ(r.table_plane_in_base->offset_m, 0.08);
  EXPECT_DOUBLE_EQ(r.stddev.at("base_from_camera.tz_m"), 0.0004);
  ASSERT_TRUE(r.loo);
  EXPECT_DOUBLE_EQ(r.loo->rms_mm, 0.2);
  ASSERT_EQ(r.loo->per_view.size(), 1u);
  EXPECT_EQ(r.arm.kind, ArmKind::kDobotMagician);
  ASSERT_TRUE(r.arm.dobot);
  EXPECT_DOUBLE_EQ(r.arm.dobot->tool_offset_z_mm, 12);
  EXPECT_TRUE(r.BaseFromCamera().isApprox(c.base_from_camera));
}

TEST(CalibrationIo, EyeInHandCameraFollowsFlange) {
  HandEyeCalibration c;
  c.setup = HandEyeSetup::kEyeInHand;
  c.flange_from_camera = SomePose(0.1, {0, 0.05, 0.02});
  c.base_from_marker = SomePose(0.2, {0.5, 0, 0});
  c.intrinsics = Intrinsics::RealSenseD435();
  test::TempDir dir;
  SaveCalibration(c, dir / "c.json");
  const auto r = LoadCalibration(dir / "c.json");
  const Eigen::Isometry3d flange = BaseFromFlange({200, 10, 30, 45});
  EXPECT_TRUE(r.BaseFromCamera(flange).isApprox(flange * c.flange_from_camera, 1e-12));
  EXPECT_NEAR(flange.translation().x(), 0.2, 1e-15);
}

TEST(CalibrationIo, RejectsBadFiles) {
  test::TempDir dir;
  auto write = [&](const std::string& s) {
    WriteFileAtomic(dir / "c.json", s);
    return dir / "c.json";
  };
  EXPECT_THROW(LoadCalibration(dir / "missing.json"), InputError);
  EXPECT_THROW(LoadCalibration(write("{\"format\": \"other\"}")), InputError);
  HandEyeCalibration c;
  c.intrinsics = Intrinsics::RealSenseD435();
  nlohmann::json j = ToJson(c);
  j["base_from_camera"][0][0] = 2.0;  // not a rotation
  try {
    LoadCalibration(write(j.dump()));
    FAIL() << "a non-rigid matrix was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("base_from_camera"), std::string::npos) << e.what();
  }
  j = ToJson(c);
  j["observability"]["observable"] = false;
  j["observability"]["unobservable"] = {"camera z and marker z are not separately observable"};
  try {
    LoadCalibration(write(j.dump()));
    FAIL() << "an unobservable calibration was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("camera z"), std::string::npos) << e.what();
  }
  j = ToJson(c);
  j.erase("flange_from_marker");
  EXPECT_THROW(LoadCalibration(write(j.dump())), InputError);
}

TEST(CalibrationIo, AcceptsTheOldSchemaKeyAndNamesArmKinds) {
  test::TempDir dir;
  HandEyeCalibration c;
  c.intrinsics = Intrinsics::RealSenseD435();
  nlohmann::json j = ToJson(c);
  EXPECT_EQ(j.at("format"), "grasp-calibration/1");
  EXPECT_EQ(j.at("arm").at("kind"), "generic_6dof");
  j.erase("format");
  j["schema"] = "grasp-calibration/1";
  WriteFileAtomic(dir / "c.json", j.dump());
  EXPECT_NO_THROW(LoadCalibration(dir / "c.json"));
  j["schema"] = "grasp-calibration/2";
  WriteFileAtomic(dir / "c.json", j.dump());
  EXPECT_THROW(LoadCalibration(dir / "c.json"), InputError);
  j.erase("schema");  // the calibration file always had a tag: untagged is refused
  WriteFileAtomic(dir / "c.json", j.dump());
  EXPECT_THROW(LoadCalibration(dir / "c.json"), InputError);
  // CheckFormatTag itself.
  EXPECT_NO_THROW(CheckFormatTag(nlohmann::json::object(), "grasp-x/1", "x", Untagged::kAccepted));
  EXPECT_NO_THROW(CheckFormatTag({{"schema", "grasp-x/1"}}, "grasp-x/1", "x"));
  EXPECT_THROW(CheckFormatTag({{"format", 1}}, "grasp-x/1", "x"), InputError);
  EXPECT_EQ(ArmKindFromString("dobot_magician", "arm"), ArmKind::kDobotMagician);
  EXPECT_EQ(ToString(ArmKind::kGeneric6Dof), "generic_6dof");
  EXPECT_THROW(ArmKindFromString("ur5", "arm"), InputError);
}
}  // namespace
}  // namespace grasp::calibrate
