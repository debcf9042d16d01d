#include <grasp/core/camera.h>

#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <grasp/core/camera_io.h>
#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp {
namespace {

TEST(Intrinsics, ProjectInvertsBackProject) {
  const Intrinsics k = Intrinsics::RealSenseD435();
  const Eigen::Vector3d p = k.BackProject(100.5, 300.25, 0.6);
  EXPECT_NEAR(p.z(), 0.6, 1e-12);
  const Eigen::Vector2d uv = k.Project(p);
  EXPECT_NEAR(uv.x(), 100.5, 1e-9);
  EXPECT_NEAR(uv.y(), 300.25, 1e-9);
  // The principal point looks straight ahead.
  EXPECT_NEAR((k.Ray(k.cx, k.cy) - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_NEAR(k.Ray(10, 470).norm(), 1, 1e-12);
}

TEST(Intrinsics, RangeToZShrinksOffAxis) {
  const Intrinsics k = Intrinsics::NominalKinect();
  EXPECT_NEAR(k.RangeToZ(k.cx, k.cy, 0.8), 0.8, 1e-12);
  const double z = k.RangeToZ(0, 0, 0.8);
  EXPECT_LT(z, 0.8);
  // The point at that z-depth through the pixel lies at the given range.
  EXPECT_NEAR(k.BackProject(0, 0, z).norm(), 0.8, 1e-9);
}

TEST(Intrinsics, JsonRoundTripAndErrorsNameTheSource) {
  const Intrinsics k = Intrinsics::RealSenseD435();
  const Intrinsics back = IntrinsicsFromJson(ToJson(k), "k");
  EXPECT_EQ(back.fx, k.fx);
  EXPECT_EQ(back.cy, k.cy);
  EXPECT_EQ(back.width, k.width);
  nlohmann::json bad = ToJson(k);
  bad["fx"] = -1;
  try {
    IntrinsicsFromJson(bad, "cam.json");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cam.json"), std::string::npos) << e.what();
  }
  test::TempDir tmp;
  WriteFileAtomic(tmp.path() / "k.json", ToJson(k).dump());
  EXPECT_EQ(LoadIntrinsics(tmp.path() / "k.json").fy, k.fy);
  EXPECT_THROW(LoadIntrinsics(tmp.path() / "missing.json"), InputError);
}

}  // namespace
}  // namespace grasp
