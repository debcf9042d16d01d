#include <grasp/calibrate/closed_form_kabsch.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/rotations.h>
#include <grasp/calibrate/synth_recording.h>

namespace grasp::calib {
namespace {

// On a line of poses with a flange that never turns, the camera's rotation follows from the displacements (up to
// the rotation about the line) and M from the first view: a usable start, with M's height from the fact.
TEST(ClosedFormKabsch, UsableStartOnALineOfPoses) {
  SynthRecordingOptions o;
  o.motion = SynthMotion::kCollinear;
  o.num_poses = 12;
  o.corner_noise_px = 0.1;
  o.seed = 31;
  const SynthRecording s = MakeSynthRecording(o);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const auto cm = CameraFromMarkerPnP(p);
  std::vector<int> idx;
  for (int i = 0; i < p.NumViews(); ++i)
    if (cm[i]) idx.push_back(i);
  ASSERT_GE(idx.size(), 3u);
  const auto e = ClosedFormKabsch(p, cm, idx);
  ASSERT_TRUE(e);
  EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 10.0);
  EXPECT_LT(TranslationErrorMm(e->camera_pose, s.base_from_camera), 100.0);
  EXPECT_DOUBLE_EQ(e->marker_pose.translation().z(), *s.recording.facts.marker_z_in_flange_m);
  EXPECT_DOUBLE_EQ(e->marker_pose.translation().x(), 0.0);  // the offset on the flange is not observable here
  // Every view predicts the marker where the camera saw it, to the scale of the arm's reach.
  for (int i : idx) {
    const Eigen::Isometry3d pred = e->camera_pose.inverse() * p.arm_poses[i] * e->marker_pose;
    EXPECT_LT((pred.translation() - cm[i]->translation()).norm(), 0.1) << i;
  }
}

}  // namespace
}  // namespace grasp::calib
