#include <grasp/calibrate/closed_form_dof6.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/rotations.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/core/math.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

SynthRecording Make6(int poses, double px, uint64_t seed) {
  SynthRecordingOptions o;
  o.motion = SynthMotion::kSixDof;
  o.num_poses = poses;
  o.corner_noise_px = px;
  o.give_marker_height = false;
  o.seed = seed;
  return MakeSynthRecording(o);
}

TEST(ClosedFormDof6, RecoversBothTransformsOnTiltingMotion) {
  const SynthRecording s = Make6(15, 0.2, 41);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const auto e = ClosedFormDof6(p, CameraFromMarkerPnP(p));
  ASSERT_TRUE(e);
  EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 2.0);
  EXPECT_LT(TranslationErrorMm(e->camera_pose, s.base_from_camera), 20.0);
  EXPECT_LT(RotationErrorDeg(e->marker_pose, s.flange_from_marker), 2.0);
  EXPECT_LT(TranslationErrorMm(e->marker_pose, s.flange_from_marker), 20.0);
}

TEST(ClosedFormDof6, SurvivesAFlippedMarkerPoseAndNeedsThreeViews) {
  const SynthRecording s = Make6(15, 0.2, 42);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  auto cm = CameraFromMarkerPnP(p);
  // One PnP rotation flipped by 180 degrees about the marker's x: the second pass leaves it out.
  cm[4]->linear() = cm[4]->linear() * Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const auto e = ClosedFormDof6(p, cm);
  ASSERT_TRUE(e);
  EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 2.0);
  for (size_t i = 2; i < cm.size(); ++i) cm[i].reset();
  EXPECT_FALSE(ClosedFormDof6(p, cm));
}

}  // namespace
}  // namespace grasp::calibrate
