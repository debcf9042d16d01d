#include <grasp/calibrate/bundle_adjustment.h>

#include <gtest/gtest.h>

#include <grasp/calibrate/rotations.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {
using namespace sim;
namespace {

SynthRecording Make(int poses, uint64_t seed, bool height = true) {
  SynthRecordingOptions o;
  o.num_poses = poses;
  o.give_marker_height = height;
  o.seed = seed;
  return MakeSynthRecording(o);
}

HandEyeEstimate Truth(const SynthRecording& s) {
  HandEyeEstimate e;
  e.camera_pose = s.base_from_camera;
  e.marker_pose = s.flange_from_marker;
  return e;
}

// The options carry the Ceres settings the solve has always used (COLMAP's solver_options style).
TEST(BundleAdjustment, DefaultSolverOptionsAreTheSolveSettings) {
  const HandEyeOptions o;
  EXPECT_EQ(o.solver_options.linear_solver_type, ceres::DENSE_QR);
  EXPECT_EQ(o.solver_options.max_num_iterations, 200);
  EXPECT_EQ(o.solver_options.num_threads, 1);
  EXPECT_EQ(o.solver_options.function_tolerance, 1e-12);
  EXPECT_EQ(o.solver_options.parameter_tolerance, 1e-12);
  EXPECT_EQ(o.solver_options.gradient_tolerance, 1e-14);
  EXPECT_EQ(o.covariance_options.algorithm_type, ceres::DENSE_SVD);
  EXPECT_EQ(o.covariance_options.num_threads, 1);
  HandEyeOptions bad;
  bad.solver_options.max_num_iterations = 0;
  EXPECT_THROW(bad.Check(), InputError);
}

TEST(BundleAdjustment, ParametersRoundTripAnEstimate) {
  const SynthRecording s = Make(4, 1);
  const BundleAdjustmentParameters x(Truth(s), 4);
  ASSERT_EQ(x.arm.size(), 4u);
  EXPECT_EQ(x.arm[2][5], 0.0);
  const HandEyeEstimate e = x.Estimate();
  EXPECT_LT(RotationErrorDeg(e.camera_pose, s.base_from_camera), 1e-9);
  EXPECT_LT(TranslationErrorMm(e.marker_pose, s.flange_from_marker), 1e-9);
}

TEST(BundleAdjustment, SetUpCountsViewsCornersAndFacts) {
  const SynthRecording s = Make(6, 2);
  HandEyeProblem p = ProblemFromRecording(s.recording);
  p.corners[3] = CornerObservation{};  // a view without corners is left out
  BundleAdjustmentParameters x(Truth(s), p.NumViews());
  ceres::Problem problem;
  const BundleAdjustmentContents c = BuildHandEyeProblem(p, HandEyeOptions{}, true, &x, &problem);
  EXPECT_EQ(c.views, 5);
  int corners = 0;
  for (const auto& o : p.corners) corners += static_cast<int>(o.size());
  EXPECT_EQ(c.corners, corners);
  EXPECT_EQ(c.arm_blocks.size(), 5u);
  ASSERT_EQ(c.fixed.size(), 1u);
  EXPECT_NE(c.fixed[0].find("marker z on the flange"), std::string::npos);
  // corners + one arm prior per view
  EXPECT_EQ(problem.NumResidualBlocks(), corners + 5);
  // The height fact leaves 11 free coordinates, without "marker z on the flange".
  const std::vector<ParameterName> names = FreeParameterNames(p);
  ASSERT_EQ(names.size(), 11u);
  for (const auto& n : names) EXPECT_NE(n.words, "marker z on the flange");
}

TEST(BundleAdjustment, StepsFromTheTruthKeepItAndGiveStddev) {
  const SynthRecording s = Make(15, 3);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  HandEyeOptions o;
  o.corner_sigma_px = 0.3;
  BundleAdjustmentParameters x(Truth(s), p.NumViews());
  ceres::Problem problem;
  const BundleAdjustmentContents c = BuildHandEyeProblem(p, o, true, &x, &problem);
  const ceres::Solver::Summary summary = SolveBundleAdjustment(o, &problem);
  EXPECT_NE(summary.termination_type, ceres::FAILURE);
  EXPECT_LE(summary.final_cost, summary.initial_cost);
  const HandEyeEstimate e = x.Estimate();
  EXPECT_LT(TranslationErrorMm(e.camera_pose, s.base_from_camera), 2.0);
  const ReprojectionRms rms = ComputeReprojectionRms(p, e);
  EXPECT_GT(rms.px, 0.1);
  EXPECT_LT(rms.px, 0.8);
  ceres::Problem plain;
  const BundleAdjustmentContents pc = BuildHandEyeProblem(p, o, false, &x, &plain);
  const Eigen::MatrixXd info = MarginalInformation(p, &x, pc.arm_blocks, &plain);
  ASSERT_EQ(info.rows(), 11);
  EXPECT_LT((info - info.transpose()).norm(), 1e-6 * info.norm());
  EXPECT_GT(info.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff(), 0.0);
  const auto sd = CovarianceStddev(p, o, x, c.corners, 11, summary.final_cost, &problem);
  EXPECT_EQ(sd.size(), 11u);  // 3 + 3 + 3 + 2 (M's z is fixed)
  EXPECT_TRUE(sd.count("base_from_camera.tz_m"));
  EXPECT_FALSE(sd.count("flange_from_marker.tz_m"));
  for (const auto& [k, v] : sd) EXPECT_GT(v, 0) << k;
}

TEST(BundleAdjustment, RefineNamesWhatIsUnobservable) {
  const SynthRecording s = Make(12, 4, false);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const HandEyeReport r = RefineHandEye(p, Truth(s), HandEyeOptions{});
  EXPECT_FALSE(r.success);
  EXPECT_EQ(r.closed_form, ClosedForm::kNone);
  EXPECT_NE(r.message.find("does not determine"), std::string::npos);
  EXPECT_NE(UnobservableMessage(p, r.observability).find("marker's measured height"), std::string::npos);
  // The library names the fact, not a command-line flag.
  EXPECT_EQ(r.message.find("--"), std::string::npos) << r.message;
}

TEST(BundleAdjustment, FactsMustFitTheSetup) {
  const SynthRecording s = Make(4, 5);
  HandEyeProblem p = ProblemFromRecording(s.recording);
  EXPECT_NO_THROW(CheckFactsFitSetup(p));
  p.facts.camera_z_in_flange_m = 0.01;
  EXPECT_THROW(CheckFactsFitSetup(p), InputError);
}

}  // namespace
}  // namespace grasp::calibrate
