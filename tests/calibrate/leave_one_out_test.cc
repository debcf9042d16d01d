#include <grasp/calibrate/leave_one_out.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/sim/synth_recording.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

TEST(LeaveOneOut, TheTruthPredictsEveryViewAndFailuresAreNamed) {
  SynthRecordingOptions o;
  o.num_poses = 6;
  o.corner_noise_px = 0;
  o.robot_noise_mm = 0;
  o.robot_noise_deg = 0;
  o.seed = 51;
  const SynthRecording s = MakeSynthRecording(o);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  HandEyeEstimate truth;
  truth.camera_pose = s.base_from_camera;
  truth.marker_pose = s.flange_from_marker;
  int calls = 0;
  const LeaveOneOut l = LeaveOneOutResiduals(p, [&](const HandEyeProblem& q) -> std::optional<HandEyeEstimate> {
    EXPECT_EQ(q.NumViews(), p.NumViews() - 1);
    EXPECT_EQ(q.view_names.size(), q.corners.size());
    return calls++ == 2 ? std::nullopt : std::optional<HandEyeEstimate>(truth);
  });
  EXPECT_EQ(calls, p.NumViews());
  ASSERT_EQ(l.per_view.size(), static_cast<size_t>(p.NumViews()));
  EXPECT_LT(l.rms_px, 1e-3);
  EXPECT_LT(l.rms_mm, 1e-3);
  EXPECT_EQ(l.per_view[2].view, p.view_names[2]);
  EXPECT_TRUE(std::isnan(l.per_view[2].rms_px));
  EXPECT_LT(l.per_view[3].rms_px, 1e-3);
}

TEST(LeaveOneOut, NoSuccessfulSolveGivesNan) {
  SynthRecordingOptions o;
  o.num_poses = 3;
  const HandEyeProblem p = ProblemFromRecording(MakeSynthRecording(o).recording);
  const LeaveOneOut l = LeaveOneOutResiduals(p, [](const HandEyeProblem&) { return std::nullopt; });
  EXPECT_TRUE(std::isnan(l.rms_px));
  EXPECT_EQ(l.per_view.size(), 3u);
}

}  // namespace
}  // namespace grasp::calibrate
