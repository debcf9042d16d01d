#include <grasp/calibrate/hand_eye_problem.h>

#include <gtest/gtest.h>

#include <grasp/sim/synth_recording.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

TEST(HandEyeProblem, FromRecordingDropsViewsWithFewCornersAndInvertsForEyeInHand) {
  SynthRecordingOptions o;
  o.num_poses = 5;
  o.seed = 71;
  SynthRecording s = MakeSynthRecording(o);
  s.recording.views[1].corners->ids.resize(3);
  s.recording.views[1].corners->pixels.resize(3);
  s.recording.views[3].corners.reset();
  std::vector<std::string> dropped;
  HandEyeProblem p = ProblemFromRecording(s.recording, &dropped);
  EXPECT_EQ(p.NumViews(), 3);
  EXPECT_EQ(dropped, (std::vector<std::string>{s.recording.views[1].name, s.recording.views[3].name}));
  EXPECT_EQ(p.view_names[1], s.recording.views[2].name);
  EXPECT_TRUE(p.arm_poses[1].isApprox(s.recording.views[2].base_from_flange));
  s.recording.setup = HandEyeSetup::kEyeInHand;
  p = ProblemFromRecording(s.recording);
  EXPECT_TRUE(p.arm_poses[0].isApprox(s.recording.views[0].base_from_flange.inverse()));
}

TEST(HandEyeProblem, ViewErrorsAreZeroAtTheTruthAndTheHeightFactMovesBothTogether) {
  SynthRecordingOptions o;
  o.num_poses = 4;
  o.corner_noise_px = 0;
  o.robot_noise_mm = 0;
  o.robot_noise_deg = 0;
  o.seed = 72;
  const SynthRecording s = MakeSynthRecording(o);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  EXPECT_TRUE(IsFourAxisMotion(p));
  EXPECT_TRUE(FixesMarkerZ(p));
  EXPECT_FALSE(FixesCameraZ(p));
  HandEyeEstimate e;
  e.camera_pose = s.base_from_camera;
  e.marker_pose = s.flange_from_marker;
  const ViewResiduals r = ViewErrors(p, 2, e);
  ASSERT_EQ(r.px.size(), p.corners[2].size());
  for (size_t k = 0; k < r.px.size(); ++k) {
    EXPECT_LT(r.px[k], 1e-6);
    EXPECT_LT(r.mm[k], 1e-6);
  }
  // Moving M's z off the fact and back along the null direction changes no image.
  HandEyeEstimate off = e;
  off.marker_pose.translation().z() += 0.01;
  off.camera_pose.translation().z() += 0.01;
  const HandEyeEstimate back = ApplyHeightFact(p, off);
  EXPECT_DOUBLE_EQ(back.marker_pose.translation().z(), *p.facts.marker_z_in_flange_m);
  EXPECT_NEAR(back.camera_pose.translation().z(), s.base_from_camera.translation().z(), 1e-12);
}

TEST(HandEyeProblem, NamesAndClosedFormStrings) {
  EXPECT_EQ(CameraPoseName(HandEyeSetup::kEyeToHand), "base_from_camera");
  EXPECT_EQ(MarkerPoseName(HandEyeSetup::kEyeInHand), "base_from_marker");
  const auto n = TangentNames(HandEyeSetup::kEyeToHand);
  ASSERT_EQ(n.size(), 12u);
  EXPECT_EQ(n[5].words, "camera z in the base");
  EXPECT_TRUE(n[5].translation);
  EXPECT_FALSE(n[6].translation);
  EXPECT_EQ(ToString(ClosedForm::kDof4Linear), "dof4_linear");
  EXPECT_EQ(ToString(ClosedForm::kDof4Kabsch), "dof4_kabsch");
  EXPECT_EQ(ToString(ClosedForm::kDof6Kronecker), "dof6_kronecker");
}

}  // namespace
}  // namespace grasp::calibrate
