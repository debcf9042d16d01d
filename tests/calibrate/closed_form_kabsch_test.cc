#include <grasp/calibrate/closed_form_kabsch.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/rotations.h>
#include <grasp/sim/synth_recording.h>

namespace grasp::calibrate {
using namespace sim;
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
  // A line leaves the camera's rotation about it open, so only what the data fixes is checked: M's height (the fact),
  // its offset on the flange (0, unobservable) and the marker's displacements along the line as the camera saw them.
  EXPECT_DOUBLE_EQ(e->marker_pose.translation().z(), *s.recording.facts.marker_z_in_flange_m);
  EXPECT_DOUBLE_EQ(e->marker_pose.translation().x(), 0.0);
  const Eigen::Isometry3d pred0 = e->camera_pose.inverse() * p.arm_poses[idx[0]] * e->marker_pose;
  for (int i : idx) {
    const Eigen::Isometry3d pred = e->camera_pose.inverse() * p.arm_poses[i] * e->marker_pose;
    const Eigen::Vector3d seen = cm[i]->translation() - cm[idx[0]]->translation();
    EXPECT_LT((pred.translation() - pred0.translation() - seen).norm(), 0.005) << i;
  }
}

}  // namespace
}  // namespace grasp::calibrate
