#include <grasp/calibrate/recording.h>
#include <grasp/calibrate/recording_io.h>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp::calibrate {
using namespace kinematics;
namespace {

Recording Small() {
  Recording r;
  r.setup = HandEyeSetup::kEyeToHand;
  r.camera.intrinsics = Intrinsics::RealSenseD435();
  r.camera.distortion = std::array<double, 5>{0.01, 0, 0, 0, 0};
  r.arm.kind = ArmKind::kDobotMagician;
  r.arm.dobot = DobotGeometry{};
  r.facts.marker_z_in_flange_m = 0.015;
  TouchedPoint tp;
  tp.p_in_camera = {0.1, 0.0, 0.4};
  tp.p_in_base = {0.2, 0.0, -0.1};
  r.facts.touched_points.push_back(tp);
  RecordingView v;
  v.name = "000";
  v.dobot = DobotPose{200, 10, 20, 30};
  v.base_from_flange = BaseFromFlange(*v.dobot);
  v.joints = DobotJoints{1, 20, 30, 29};
  v.corners = CornerObservation{{0, 3}, {{10.5, 20.25}, {30, 40}}};
  r.views.push_back(v);
  return r;
}

TEST(Recording, RoundTrip) {
  test::TempDir dir;
  SaveRecording(Small(), dir / "r.json");
  const Recording r = LoadRecording(dir / "r.json");
  ASSERT_EQ(r.views.size(), 1u);
  EXPECT_EQ(r.views[0].name, "000");
  ASSERT_TRUE(r.views[0].dobot);
  EXPECT_DOUBLE_EQ(r.views[0].dobot->r_deg, 30);
  EXPECT_TRUE(r.views[0].base_from_flange.isApprox(BaseFromFlange({200, 10, 20, 30})));
  ASSERT_TRUE(r.views[0].corners);
  EXPECT_DOUBLE_EQ(r.views[0].corners->pixels[0].y(), 20.25);
  EXPECT_EQ(r.views[0].corners->ids[1], 3);
  ASSERT_TRUE(r.facts.marker_z_in_flange_m);
  EXPECT_DOUBLE_EQ(*r.facts.marker_z_in_flange_m, 0.015);
  ASSERT_EQ(r.facts.touched_points.size(), 1u);
  EXPECT_DOUBLE_EQ(r.facts.touched_points[0].p_in_base.z(), -0.1);
  EXPECT_EQ(r.folder, dir.path());
  EXPECT_EQ(r.Resolve("a.png"), dir / "a.png");
}

TEST(Recording, BadInputNamesTheField) {
  test::TempDir dir;
  nlohmann::json j = ToJson(Small());
  j["views"][0].erase("dobot");
  WriteFileAtomic(dir / "r.json", j.dump());
  try {
    LoadRecording(dir / "r.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "r.json").string() + ": /views/0: needs \"dobot\"", 0), 0u)
        << e.what();
  }
  j = ToJson(Small());
  j["views"][0]["corners"][0]["id"] = 99;  // the board has 16 corners
  WriteFileAtomic(dir / "r.json", j.dump());
  EXPECT_THROW(LoadRecording(dir / "r.json"), InputError);
  j = ToJson(Small());
  j["setup"] = "eye_on_hand";
  WriteFileAtomic(dir / "r.json", j.dump());
  EXPECT_THROW(LoadRecording(dir / "r.json"), InputError);
  j = ToJson(Small());
  j["views"][0].erase("corners");  // and no image to detect them in
  WriteFileAtomic(dir / "r.json", j.dump());
  EXPECT_THROW(LoadRecording(dir / "r.json"), InputError);
}

// A wrong JSON type inside an array of numbers (once an unnamed json type_error, exit 1): an InputError naming the
// file and the entry.
TEST(Recording, AWrongTypeInANumberArrayNamesTheEntry) {
  test::TempDir dir;
  for (const char* field : {"distortion", "joints_deg"}) {
    nlohmann::json j = ToJson(Small());
    nlohmann::json& a = std::string(field) == "distortion" ? j["distortion"] : j["views"][0]["joints_deg"];
    ASSERT_TRUE(a.is_array()) << field;
    a[1] = nlohmann::json{{"x", 1}};
    WriteFileAtomic(dir / "r.json", j.dump());
    try {
      LoadRecording(dir / "r.json");
      ADD_FAILURE() << field;
    } catch (const InputError& e) {
      const std::string m = e.what();
      const std::string pointer = std::string(field) == "distortion" ? "/distortion/1" : "/views/0/joints_deg/1";
      EXPECT_EQ(m, (dir / "r.json").string() + ": " + pointer + ": must be a number, got an object") << m;
    }
  }
}

TEST(Recording, DetectCornersNeedsTheImage) {
  test::TempDir dir;
  Recording r = Small();
  r.folder = dir.path();
  r.views[0].corners.reset();
  r.views[0].image = "missing.png";
  EXPECT_THROW(DetectCorners(&r), InputError);
}

TEST(Recording, AcceptsTheOldSchemaKey) {
  test::TempDir dir;
  nlohmann::json j = ToJson(Small());
  EXPECT_EQ(j.at("format"), "grasp-recording/1");
  j.erase("format");
  j["schema"] = "grasp-recording/1";
  WriteFileAtomic(dir / "r.json", j.dump());
  EXPECT_EQ(LoadRecording(dir / "r.json").views.size(), Small().views.size());
  j["schema"] = "grasp-session/1";
  WriteFileAtomic(dir / "r.json", j.dump());
  EXPECT_THROW(LoadRecording(dir / "r.json"), InputError);
  j = ToJson(Small());
  j["arm"]["kind"] = "scara";
  WriteFileAtomic(dir / "r.json", j.dump());
  try {
    LoadRecording(dir / "r.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("r.json: /arm/kind: "), std::string::npos) << e.what();
  }
}
}  // namespace
}  // namespace grasp::calibrate
