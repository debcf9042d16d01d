#include <grasp/calibrate/closed_form_dof4.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/rotations.h>
#include <grasp/sim/synth_recording.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

SynthRecording Make(SynthMotion motion, int poses, double px, uint64_t seed) {
  SynthRecordingOptions o;
  o.motion = motion;
  o.num_poses = poses;
  o.corner_noise_px = px;
  o.seed = seed;
  return MakeSynthRecording(o);
}

TEST(ClosedFormDof4, ExactOnNoiselessDobotMotionWithTheHeightFact) {
  SynthRecordingOptions o;
  o.num_poses = 12;
  o.corner_noise_px = 0;
  o.robot_noise_mm = 0;
  o.robot_noise_deg = 0;
  o.seed = 21;
  const SynthRecording s = MakeSynthRecording(o);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  ClosedForm method = ClosedForm::kNone;
  const auto e = ClosedFormDof4(p, CameraFromMarkerPnP(p), &method);
  ASSERT_TRUE(e);
  EXPECT_EQ(method, ClosedForm::kDof4Linear);
  // PnP on noiseless corners is near exact; the translation equations then give C to well under a millimetre.
  EXPECT_LT(TranslationErrorMm(e->camera_pose, s.base_from_camera), 1.0);
  EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 0.2);
  // M's height comes from the fact, exactly.
  EXPECT_DOUBLE_EQ(e->marker_pose.translation().z(), *s.recording.facts.marker_z_in_flange_m);
}

TEST(ClosedFormDof4, NeedsFourViewsWithAMarkerPose) {
  const SynthRecording s = Make(SynthMotion::kDobot, 6, 0.3, 22);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  auto cm = CameraFromMarkerPnP(p);
  ASSERT_TRUE(ClosedFormDof4(p, cm));
  cm[0].reset();
  cm[1].reset();
  cm[2].reset();  // three left
  EXPECT_FALSE(ClosedFormDof4(p, cm));
}

// Four and five views (12 and 15 equations for the 18 unknowns of the linear form) are rank-deficient by count:
// the Kabsch start answers (a calibration session solves after every view from the fourth on; the singular value
// the rank test read did not exist below six views).
TEST(ClosedFormDof4, FourAndFiveViewsTakeTheKabschStart) {
  for (int n : {4, 5}) {
    const SynthRecording s = Make(SynthMotion::kDobot, n, 0.3, 30 + n);
    const HandEyeProblem p = ProblemFromRecording(s.recording);
    ClosedForm method = ClosedForm::kNone;
    const auto e = ClosedFormDof4(p, CameraFromMarkerPnP(p), &method);
    ASSERT_TRUE(e) << n;
    EXPECT_EQ(method, ClosedForm::kDof4Kabsch) << n;
    EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 5.0) << n;
  }
}

TEST(ClosedFormDof4, FallsBackToKabschOnALine) {
  const SynthRecording s = Make(SynthMotion::kCollinear, 10, 0.3, 23);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  ClosedForm method = ClosedForm::kNone;
  const auto e = ClosedFormDof4(p, CameraFromMarkerPnP(p), &method);
  ASSERT_TRUE(e);
  EXPECT_EQ(method, ClosedForm::kDof4Kabsch);
}

}  // namespace
}  // namespace grasp::calibrate
