#include <grasp/sim/synth_recording.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/hand_eye.h>
#include <grasp/calibrate/recording_io.h>
#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp::sim {
using namespace calibrate;
using namespace kinematics;
namespace {

TEST(SynthRecording, DobotPosesAreReachableAndTheMarkerIsInView) {
  SynthRecordingOptions o;
  o.seed = 3;
  const SynthRecording s = MakeSynthRecording(o);
  ASSERT_EQ(s.recording.views.size(), 20u);
  EXPECT_EQ(s.recording.arm.kind, ArmKind::kDobotMagician);
  ASSERT_TRUE(s.recording.facts.marker_z_in_flange_m);
  EXPECT_DOUBLE_EQ(*s.recording.facts.marker_z_in_flange_m, s.flange_from_marker.translation().z());
  for (size_t i = 0; i < s.recording.views.size(); ++i) {
    const auto& v = s.recording.views[i];
    ASSERT_TRUE(v.dobot && v.joints && v.corners);
    EXPECT_NO_THROW(CheckJointLimits(*v.joints, o.dobot));
    // The reported pose is the joints' forward kinematics off by the arm's repeatability (0.2 mm a axis).
    const DobotPose fk = ForwardKinematics(*v.joints, o.dobot);
    EXPECT_LT(std::abs(fk.x_mm - v.dobot->x_mm), 1.5);
    EXPECT_LT(std::abs(fk.z_mm - v.dobot->z_mm), 1.5);
    EXPECT_LT(std::abs(std::remainder(fk.r_deg - v.dobot->r_deg, 360.0)), 0.4);
    EXPECT_EQ(v.corners->size(), 16u);
    for (const auto& px : v.corners->pixels) {
      EXPECT_GT(px.x(), 0);
      EXPECT_LT(px.x(), 640);
      EXPECT_GT(px.y(), 0);
      EXPECT_LT(px.y(), 480);
    }
  }
}

TEST(SynthRecording, SameSeedSameRecording) {
  SynthRecordingOptions o;
  o.seed = 9;
  o.num_poses = 5;
  const auto a = MakeSynthRecording(o), b = MakeSynthRecording(o);
  EXPECT_EQ(ToJson(a.recording).dump(), ToJson(b.recording).dump());
  o.seed = 10;
  EXPECT_NE(ToJson(MakeSynthRecording(o).recording).dump(), ToJson(a.recording).dump());
}

TEST(SynthRecording, SavedAndLoadedRecordingSolvesTheSame) {
  SynthRecordingOptions o;
  o.seed = 4;
  const SynthRecording s = MakeSynthRecording(o);
  test::TempDir dir;
  SaveRecording(s.recording, dir / "r.json");
  const Recording r = LoadRecording(dir / "r.json");
  ASSERT_EQ(r.views.size(), s.recording.views.size());
  const HandEyeReport a = SolveHandEye(ProblemFromRecording(s.recording));
  const HandEyeReport b = SolveHandEye(ProblemFromRecording(r));
  ASSERT_TRUE(a.success && b.success);
  EXPECT_LT(TranslationErrorMm(a.estimate.camera_pose, b.estimate.camera_pose), 1e-3);
}

// The real end-to-end path: the ChArUco board drawn by cv::aruco, warped into the camera's view, detected, and
// calibrated; the detected corners agree with the projection of the true corners.
TEST(SynthRecording, RenderedImagesAreDetectedAndCalibrate) {
  test::TempDir dir;
  SynthRecordingOptions o;
  o.seed = 5;
  o.num_poses = 12;
  // A larger board than the default (rendered at this distance it covers ~120 px).
  o.marker.cols = 6;
  o.marker.rows = 6;
  o.marker.square_m = 0.016;
  o.marker.marker_m = 0.012;
  o.image_dir = dir.path();
  SynthRecording s = MakeSynthRecording(o);
  SaveRecording(s.recording, dir / "r.json");
  Recording r = LoadRecording(dir / "r.json");
  const auto failed = DetectCorners(&r);
  EXPECT_LE(failed.size(), 1u);
  const Eigen::Isometry3d camera_from_base = s.base_from_camera.inverse();
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i < r.views.size(); ++i) {
    const auto& obs = *r.views[i].corners;
    const Eigen::Isometry3d cm = camera_from_base * s.true_base_from_flange[i] * s.flange_from_marker;
    for (size_t k = 0; k < obs.size(); ++k) {
      const Eigen::Vector2d truth = r.camera.Project(cm * r.marker.CornerInMarker(obs.ids[k]));
      const double e = (truth - obs.pixels[k]).norm();
      EXPECT_LT(e, 1.5) << "view " << i << " corner " << obs.ids[k];
      sum += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 100);
  EXPECT_LT(std::sqrt(sum / n), 0.8);  // detection on the rendered board: measured 0.58 px
  const HandEyeReport rep = SolveHandEye(ProblemFromRecording(r));
  ASSERT_TRUE(rep.success) << rep.message;
  EXPECT_LT(TranslationErrorMm(rep.estimate.camera_pose, s.base_from_camera), 3.0);
  EXPECT_LT(RotationErrorDeg(rep.estimate.camera_pose, s.base_from_camera), 0.3);
}

TEST(SynthRecording, BadOptionsAreErrors) {
  SynthRecordingOptions o;
  o.num_poses = 1;
  EXPECT_THROW(MakeSynthRecording(o), InputError);
  o = SynthRecordingOptions{};
  o.corner_noise_px = -1;
  EXPECT_THROW(MakeSynthRecording(o), InputError);
}

TEST(SynthRecording, MotionNamesAndSavedImagePaths) {
  for (SynthMotion m : {SynthMotion::kDobot, SynthMotion::kSixDof, SynthMotion::kCollinear})
    EXPECT_EQ(SynthMotionFromString(ToString(m), "motion"), m);
  EXPECT_EQ(ToString(SynthMotion::kSixDof), "6dof");
  EXPECT_THROW(SynthMotionFromString("scara", "motion"), InputError);
  test::TempDir dir;
  SynthRecordingOptions o;
  o.num_poses = 2;
  o.image_dir = dir.path() / "img";
  const SynthRecording s = MakeSynthRecording(o);
  std::filesystem::create_directories(dir.path() / "rec");
  SaveSynthRecording(s, o, dir.path() / "rec" / "r.json");
  const Recording r = LoadRecording(dir.path() / "rec" / "r.json");
  // Named relative to the recording's folder, and found from there.
  EXPECT_EQ(r.views[0].image.rfind("../img/", 0), 0u) << r.views[0].image;
  EXPECT_TRUE(std::filesystem::exists(r.Resolve(r.views[0].image)));
}
}  // namespace
}  // namespace grasp::sim
