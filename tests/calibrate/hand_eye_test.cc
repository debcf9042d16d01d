#include <grasp/calibrate/hand_eye.h>

#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

SynthRecording Make(SynthMotion motion, int poses, double px, bool height, uint64_t seed) {
  SynthRecordingOptions o;
  o.motion = motion;
  o.num_poses = poses;
  o.corner_noise_px = px;
  o.give_marker_height = height;
  o.seed = seed;
  return MakeSynthRecording(o);
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

TEST(HandEye, Dof4WithHeightIsAccurate) {
  std::vector<double> rot, trans;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const SynthRecording s = Make(SynthMotion::kDobot, 20, 0.3, true, seed);
    const HandEyeProblem p = ProblemFromRecording(s.recording);
    ASSERT_TRUE(IsFourAxisMotion(p));
    HandEyeOptions o;
    o.corner_sigma_px = 0.3;
    const HandEyeReport r = SolveHandEye(p, o);
    ASSERT_TRUE(r.success) << r.message;
    EXPECT_EQ(r.closed_form, ClosedForm::kDof4Linear);
    rot.push_back(RotationErrorDeg(r.estimate.camera_pose, s.base_from_camera));
    trans.push_back(TranslationErrorMm(r.estimate.camera_pose, s.base_from_camera));
    EXPECT_LT(r.rms_px, 0.8);  // against the reported (noisy) arm poses
    // Every free parameter has a standard deviation; the fixed marker height has none.
    EXPECT_TRUE(r.stddev.count("base_from_camera.tz_m"));
    EXPECT_FALSE(r.stddev.count("flange_from_marker.tz_m"));
    ASSERT_FALSE(r.observability.fixed.empty());
  }
  EXPECT_LT(Median(rot), 0.1);
  EXPECT_LT(Median(trans), 1.0);
}

TEST(HandEye, Dof4ClosedFormIsAUsableStart) {
  const SynthRecording s = Make(SynthMotion::kDobot, 20, 0.3, true, 3);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const auto e = ClosedFormDof4(p, CameraFromMarkerPnP(p));
  ASSERT_TRUE(e);
  EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 3.0);
  EXPECT_LT(TranslationErrorMm(e->camera_pose, s.base_from_camera), 30.0);
}

TEST(HandEye, Dof4WithoutHeightIsRefusedNamingTheDirections) {
  const SynthRecording s = Make(SynthMotion::kDobot, 20, 0.3, false, 1);
  const HandEyeReport r = SolveHandEye(ProblemFromRecording(s.recording));
  EXPECT_FALSE(r.success);
  ASSERT_EQ(r.observability.unobservable.size(), 1u) << r.message;
  const std::string& w = r.observability.unobservable[0];
  EXPECT_NE(w.find("camera z in the base"), std::string::npos) << w;
  EXPECT_NE(w.find("marker z on the flange"), std::string::npos) << w;
  EXPECT_NE(w.find("not separately observable"), std::string::npos) << w;
  EXPECT_NE(r.message.find("marker's measured height"), std::string::npos) << r.message;
  EXPECT_TRUE(r.stddev.empty());
}

TEST(HandEye, CollinearPosesAreRefused) {
  const SynthRecording s = Make(SynthMotion::kCollinear, 15, 0.3, true, 2);
  const HandEyeReport r = SolveHandEye(ProblemFromRecording(s.recording));
  EXPECT_FALSE(r.success);
  EXPECT_GE(r.observability.unobservable.size(), 2u) << r.message;
  bool names_marker = false;
  for (const auto& w : r.observability.unobservable) names_marker |= w.find("marker") != std::string::npos;
  EXPECT_TRUE(names_marker) << r.message;
}

TEST(HandEye, TablePlaneOrTouchedPointReplacesTheHeight) {
  const SynthRecording s = Make(SynthMotion::kDobot, 20, 0.3, false, 4);
  HandEyeProblem p = ProblemFromRecording(s.recording);
  // The table at z = -0.12 m in the base, as the camera sees it.
  const Eigen::Isometry3d camera_from_base = s.base_from_camera.inverse();
  TablePlaneFact t;
  t.z_in_base_m = -0.12;
  t.plane_in_camera.normal = camera_from_base.linear() * Eigen::Vector3d::UnitZ();
  t.plane_in_camera.offset_m = -t.plane_in_camera.normal.dot(camera_from_base * Eigen::Vector3d(0, 0, -0.12));
  t.sigma_m = 0.0005;
  p.facts.table_plane = t;
  HandEyeReport r = SolveHandEye(p);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(TranslationErrorMm(r.estimate.camera_pose, s.base_from_camera), 2.0);
  EXPECT_NEAR(r.estimate.marker_pose.translation().z(), s.flange_from_marker.translation().z(), 0.002);

  p.facts.table_plane.reset();
  TouchedPoint tp;
  tp.p_in_base = Eigen::Vector3d(0.2, 0.05, -0.12);
  tp.p_in_camera = camera_from_base * tp.p_in_base;
  p.facts.touched_points.push_back(tp);
  r = SolveHandEye(p);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(TranslationErrorMm(r.estimate.camera_pose, s.base_from_camera), 2.0);
}

TEST(HandEye, Dof6IsObservableWithoutFacts) {
  const SynthRecording s = Make(SynthMotion::kSixDof, 20, 0.3, false, 5);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  EXPECT_FALSE(IsFourAxisMotion(p));
  const HandEyeReport r = SolveHandEye(p);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_EQ(r.closed_form, ClosedForm::kDof6Kronecker);
  EXPECT_LT(RotationErrorDeg(r.estimate.camera_pose, s.base_from_camera), 0.2);
  EXPECT_LT(TranslationErrorMm(r.estimate.camera_pose, s.base_from_camera), 3.0);
  // The closed form on its own.
  const auto e = ClosedFormDof6(p, CameraFromMarkerPnP(p));
  ASSERT_TRUE(e);
  EXPECT_LT(RotationErrorDeg(e->camera_pose, s.base_from_camera), 3.0);
}

TEST(HandEye, OutlierCornersDoNotPullTheSolution) {
  SynthRecording s = Make(SynthMotion::kDobot, 20, 0.3, true, 6);
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> pick(0, 15);
  for (int i = 0; i < 20; i += 3) s.recording.views[i].corners->pixels[pick(rng)] += Eigen::Vector2d(15, -10);
  HandEyeOptions o;
  o.corner_sigma_px = 0.3;
  const HandEyeReport r = SolveHandEye(ProblemFromRecording(s.recording), o);
  ASSERT_TRUE(r.success) << r.message;
  EXPECT_LT(TranslationErrorMm(r.estimate.camera_pose, s.base_from_camera), 2.0);
  EXPECT_LT(RotationErrorDeg(r.estimate.camera_pose, s.base_from_camera), 0.2);
}

TEST(HandEye, StddevAndLeaveOneOutAreConsistentWithTheNoise) {
  const SynthRecording s = Make(SynthMotion::kDobot, 20, 0.3, true, 7);
  HandEyeOptions o;
  o.corner_sigma_px = 0.3;
  o.leave_one_out = true;
  const HandEyeReport r = SolveHandEye(ProblemFromRecording(s.recording), o);
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_TRUE(r.loo);
  EXPECT_EQ(r.loo->per_view.size(), 20u);
  // Left-out views are predicted a little worse than the fit, but at the noise's scale.
  EXPECT_GT(r.loo->rms_px, 0.2);
  EXPECT_LT(r.loo->rms_px, 1.5);
  EXPECT_GT(r.loo->rms_mm, 0.0);
  EXPECT_LT(r.loo->rms_mm, 1.0);
  // The camera's position error is within 4 standard deviations on each axis.
  const Eigen::Vector3d d = r.estimate.camera_pose.translation() - s.base_from_camera.translation();
  const char* ax[3] = {"x", "y", "z"};
  for (int i = 0; i < 3; ++i) {
    const double sd = r.stddev.at(std::string("base_from_camera.t") + ax[i] + "_m");
    EXPECT_GT(sd, 1e-6);
    EXPECT_LT(std::abs(d[i]), 4 * sd + 2e-4) << ax[i];
  }
}

TEST(HandEye, OpenCvReferencesRunAndLiIsUsableOnDobotMotion) {
  const SynthRecording s = Make(SynthMotion::kDobot, 20, 0.3, true, 8);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const auto cm = CameraFromMarkerPnP(p);
  const auto li = SolveOpenCv(p, "LI", cm);
  ASSERT_TRUE(li);
  const HandEyeEstimate f = ApplyHeightFact(p, *li);
  EXPECT_DOUBLE_EQ(f.marker_pose.translation().z(), s.flange_from_marker.translation().z());
  EXPECT_LT(RotationErrorDeg(f.camera_pose, s.base_from_camera), 3.0);
  for (const auto& m : OpenCvMethods()) SolveOpenCv(p, m, cm);  // none throws
  EXPECT_THROW(SolveOpenCv(p, "NOPE", cm), grasp::InputError);
}

TEST(HandEye, WrongFactForTheSetupIsAnError) {
  const SynthRecording s = Make(SynthMotion::kDobot, 10, 0.3, false, 9);
  HandEyeProblem p = ProblemFromRecording(s.recording);
  p.facts.camera_z_in_flange_m = 0.01;
  EXPECT_THROW(SolveHandEye(p), grasp::InputError);
}

TEST(HandEye, TooFewViewsIsReported) {
  const SynthRecording s = Make(SynthMotion::kDobot, 2, 0.3, true, 10);
  const HandEyeReport r = SolveHandEye(ProblemFromRecording(s.recording));
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("at least 3 views"), std::string::npos);
}

// The 4-axis closed form needs 4 views with a marker pose; with 3, the 6-DOF Kronecker form gives the start, and
// the report must say so (it used to say dof4_linear whenever the motion was 4-axis).
TEST(HandEye, ReportsTheKroneckerFallbackWhenTheFourAxisFormGivesNothing) {
  const SynthRecording s = Make(SynthMotion::kDobot, 3, 0.3, true, 11);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  ASSERT_EQ(p.NumViews(), 3);
  ASSERT_TRUE(IsFourAxisMotion(p));
  ASSERT_FALSE(ClosedFormDof4(p, CameraFromMarkerPnP(p)));  // the 4-axis form is forced to give nothing
  const HandEyeReport r = SolveHandEye(p);
  EXPECT_EQ(r.closed_form, ClosedForm::kDof6Kronecker);
  EXPECT_EQ(ToString(r.closed_form), "dof6_kronecker");
}

// A line of poses leaves the 4-axis linear solve rank-deficient: its Kabsch fallback gives the start, and is named.
TEST(HandEye, ReportsTheKabschFallbackOnPoorMotion) {
  const SynthRecording s = Make(SynthMotion::kCollinear, 15, 0.3, true, 2);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  ASSERT_TRUE(IsFourAxisMotion(p));
  const HandEyeReport r = SolveHandEye(p);
  EXPECT_EQ(r.closed_form, ClosedForm::kDof4Kabsch);
  EXPECT_EQ(ToString(r.closed_form), "dof4_kabsch");
}

// The benchmark's 4-axis settings (bench calibrate, seed 0, the first trials) always get the linear start, so the
// Kabsch and Kronecker fallbacks play no part in its numbers.
TEST(HandEye, BenchmarkSettingsUseTheLinearFourAxisStart) {
  for (int n : {10, 20, 40})
    for (double px : {0.3, 1.0})
      for (int t = 0; t < 5; ++t) {
        SynthRecordingOptions so;
        so.num_poses = n;
        so.corner_noise_px = px;
        so.seed = t * 7 + n * 31 + (px > 0.5 ? 1 : 0);
        const SynthRecording s = MakeSynthRecording(so);
        const HandEyeProblem p = ProblemFromRecording(s.recording);
        ASSERT_TRUE(IsFourAxisMotion(p));
        ClosedForm method = ClosedForm::kNone;
        ASSERT_TRUE(ClosedFormDof4(p, CameraFromMarkerPnP(p), &method)) << n << " " << px << " " << t;
        EXPECT_EQ(method, ClosedForm::kDof4Linear) << n << " " << px << " " << t;
      }
}

}  // namespace
}  // namespace grasp::calibrate
