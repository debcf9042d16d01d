#include <grasp/calibrate/opencv_hand_eye.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/rotations.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

// Every method runs and returns proper rotations; the robot-world form (SHAH) and PARK recover the camera of an
// eye-to-hand recording with tilting motion (the AX = XB forms TSAI, HORAUD, DANIILIDIS do not on this motion; see
// `grasp bench calibrate`, whose numbers are these methods' own).
TEST(OpenCvHandEye, EveryMethodRunsAndShahAndParkRecoverTheCamera) {
  SynthRecordingOptions o;
  o.motion = SynthMotion::kSixDof;
  o.num_poses = 15;
  o.corner_noise_px = 0.1;
  o.give_marker_height = false;
  o.seed = 61;
  const SynthRecording s = MakeSynthRecording(o);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const auto cm = CameraFromMarkerPnP(p);
  ASSERT_EQ(OpenCvMethods().size(), 7u);
  for (const auto& m : OpenCvMethods()) {
    const auto e = SolveOpenCv(p, m, cm);
    ASSERT_TRUE(e) << m;
    // Rotations come back on SO(3).
    EXPECT_NEAR(e->camera_pose.linear().determinant(), 1.0, 1e-9) << m;
    EXPECT_NEAR(e->marker_pose.linear().determinant(), 1.0, 1e-9) << m;
    if (m != "SHAH" && m != "PARK") continue;
    EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 2.0) << m;
    EXPECT_LT(TranslationErrorMm(e->camera_pose, s.base_from_camera), 20.0) << m;
  }
}

TEST(OpenCvHandEye, TooFewPosesAndUnknownMethods) {
  SynthRecordingOptions o;
  o.num_poses = 5;
  const HandEyeProblem p = ProblemFromRecording(MakeSynthRecording(o).recording);
  auto cm = CameraFromMarkerPnP(p);
  EXPECT_THROW(SolveOpenCv(p, "NOPE", cm), InputError);
  EXPECT_EQ(OpenCvMethodFromString("DANIILIDIS"), OpenCvMethod::kDaniilidis);
  EXPECT_EQ(ToString(OpenCvMethod::kLi), "LI");
  EXPECT_EQ(OpenCvMethods().front(), "TSAI");
  for (size_t i = 2; i < cm.size(); ++i) cm[i].reset();
  EXPECT_FALSE(SolveOpenCv(p, "TSAI", cm));
}

}  // namespace
}  // namespace grasp::calibrate
