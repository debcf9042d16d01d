#include <grasp/calibrate/calibrate_recording.h>
#include <grasp/calibrate/calibrate_recording_io.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp::calibrate {
using namespace sim;
namespace {

SynthRecording Make(SynthMotion motion, bool height, uint64_t seed) {
  SynthRecordingOptions o;
  o.motion = motion;
  o.num_poses = 12;
  o.give_marker_height = height;
  o.seed = seed;
  return MakeSynthRecording(o);
}

TEST(CalibrateRecording, SolvesIntoACalibrationThatVerifies) {
  const SynthRecording s = Make(SynthMotion::kDobot, true, 81);
  CalibrateOptions o;
  o.corner_sigma_px = 0.3;
  o.leave_one_out = false;
  const CalibrateResult res = CalibrateRecording(s.recording, o, "rec.json");
  ASSERT_TRUE(res.report.success);
  const HandEyeCalibration& c = res.calibration;
  EXPECT_EQ(c.setup, HandEyeSetup::kEyeToHand);
  EXPECT_TRUE(c.base_from_camera.isApprox(res.report.estimate.camera_pose));
  EXPECT_EQ(c.solver.at("closed_form"), "dof4_linear");
  EXPECT_EQ(c.solver.at("views"), res.report.views_used);
  EXPECT_EQ(c.arm.kind, ArmKind::kDobotMagician);
  EXPECT_FALSE(c.loo);
  const HandEyeEstimate e = EstimateFromCalibration(c, HandEyeSetup::kEyeToHand);
  EXPECT_TRUE(e.marker_pose.isApprox(c.flange_from_marker));

  const Verification v = VerifyCalibration(s.recording, c, "cal.json");
  ASSERT_EQ(v.views.size(), 12u);
  EXPECT_NEAR(v.rms_px, c.rms_px, 1e-9);  // the same residuals the solve reported
  EXPECT_GE(v.max_px, v.views[0].rms_px);
  EXPECT_EQ(v.views[0].view, s.recording.views[0].name);
  // The verification's file format: written with its tag, read back also under the old "schema" key.
  nlohmann::json j = ToJson(v);
  EXPECT_EQ(j.at("format"), "grasp-verification/1");
  Verification back = VerificationFromJson(j, "v.json");
  EXPECT_DOUBLE_EQ(back.rms_px, v.rms_px);
  EXPECT_EQ(back.views[3].corners, v.views[3].corners);
  j.erase("format");
  j["schema"] = "grasp-verification/1";
  EXPECT_NO_THROW(VerificationFromJson(j, "v.json"));
  j["schema"] = "grasp-verification/9";
  EXPECT_THROW(VerificationFromJson(j, "v.json"), InputError);

  // A calibration of the other setup is refused, naming it.
  HandEyeCalibration other = c;
  other.setup = HandEyeSetup::kEyeInHand;
  try {
    VerifyCalibration(s.recording, other, "cal.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cal.json"), std::string::npos);
  }
}

TEST(CalibrateRecording, OverridesTheHeightAndExplainsFailures) {
  const SynthRecording s = Make(SynthMotion::kDobot, false, 82);
  try {
    CalibrateRecording(s.recording, CalibrateOptions{}, "rec.json");
    FAIL() << "a 4-axis recording without the height must not solve";
  } catch (const InputError& e) {
    const std::string w = e.what();
    EXPECT_EQ(w.rfind("rec.json: ", 0), 0u) << w;
    EXPECT_NE(w.find("unobservable: "), std::string::npos) << w;
    EXPECT_NE(w.find("eigenvalues of the information matrix"), std::string::npos) << w;
  }
  CalibrateOptions o;
  o.marker_z_in_flange_m = s.flange_from_marker.translation().z();
  o.leave_one_out = false;
  const CalibrateResult res = CalibrateRecording(s.recording, o, "rec.json");
  EXPECT_TRUE(res.report.success);
  EXPECT_DOUBLE_EQ(res.calibration.flange_from_marker.translation().z(), *o.marker_z_in_flange_m);
}

TEST(CalibrateRecording, LoadsAndDetectsCorners) {
  test::TempDir dir;
  SynthRecordingOptions o;
  o.num_poses = 3;
  o.seed = 5;
  // A board large enough to be found in the rendered images (as in synth_recording_test).
  o.marker.cols = 6;
  o.marker.rows = 6;
  o.marker.square_m = 0.016;
  o.marker.marker_m = 0.012;
  o.image_dir = dir.path() / "img";
  const SynthRecording s = MakeSynthRecording(o);
  SaveSynthRecording(s, o, dir.path() / "rec.json");
  std::vector<std::string> not_found = {"stale"};
  const Recording r = LoadRecordingWithCorners(dir.path() / "rec.json", &not_found);
  EXPECT_TRUE(not_found.empty());
  ASSERT_EQ(r.views.size(), 3u);
  for (const auto& v : r.views) {
    ASSERT_TRUE(v.corners);
    EXPECT_GE(v.corners->size(), 4u);
  }
}

}  // namespace
}  // namespace grasp::calibrate
