#include <grasp/calibrate/calibration_plan.h>
#include <grasp/calibrate/calibration_plan_io.h>

#include <gtest/gtest.h>

#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {
using namespace sim;
using namespace kinematics;
namespace {

TEST(CalibrationPlan, ProposedPosesAreReachableVisibleAndAddInformation) {
  SynthRecordingOptions so;
  so.num_poses = 6;
  so.seed = 11;
  const SynthRecording s = MakeSynthRecording(so);
  const HandEyeProblem p = ProblemFromRecording(s.recording);
  const HandEyeReport r = SolveHandEye(p);
  ASSERT_TRUE(r.success) << r.message;
  PlanCalibrationOptions o;
  o.count = 3;
  o.max_evaluations = 300;
  const CalibrationPlan plan = PlanCalibration(p, r.estimate, so.dobot, o);
  ASSERT_EQ(plan.poses.size(), 3u);
  EXPECT_GT(plan.min_eigenvalue_before, 1.0);  // the recording so far determines every free parameter
  double prev = plan.log_det_before;
  for (const auto& pp : plan.poses) {
    EXPECT_NO_THROW(CheckJointLimits(pp.joints, so.dobot));
    EXPECT_GT(pp.log_det_after, prev);
    prev = pp.log_det_after;
    // Seen by the true camera too (the estimate is close to the truth).
    const Eigen::Isometry3d cm = s.base_from_camera.inverse() * BaseFromFlange(pp.pose) * s.flange_from_marker;
    for (int id : p.marker.CornerIds()) {
      const Eigen::Vector2d u = p.camera.Project(cm * p.marker.CornerInMarker(id));
      EXPECT_GT(u.x(), 0);
      EXPECT_LT(u.x(), 640);
      EXPECT_GT(u.y(), 0);
      EXPECT_LT(u.y(), 480);
    }
  }
  // Planned poses are worth more than random ones: the same number of random views adds less.
  SynthRecordingOptions more = so;
  more.num_poses = 9;
  const HandEyeProblem pr = ProblemFromRecording(MakeSynthRecording(more).recording);
  const CalibrationPlan base = PlanCalibration(pr, r.estimate, so.dobot, {1, 20, 0.5, 10});
  EXPECT_GT(plan.poses.back().log_det_after, base.log_det_before);
}

TEST(CalibrationPlan, RejectsEyeInHandAndBadOptions) {
  SynthRecordingOptions so;
  so.num_poses = 4;
  const SynthRecording s = MakeSynthRecording(so);
  HandEyeProblem p = ProblemFromRecording(s.recording);
  HandEyeEstimate e{s.base_from_camera, s.flange_from_marker};
  PlanCalibrationOptions o;
  o.count = 0;
  EXPECT_THROW(PlanCalibration(p, e, so.dobot, o), InputError);
  p.setup = HandEyeSetup::kEyeInHand;
  EXPECT_THROW(PlanCalibration(p, e, so.dobot), InputError);
}

TEST(CalibrationPlan, FileFormatRoundTripsAndAcceptsTheOldSchemaKey) {
  CalibrationPlan plan;
  plan.log_det_before = -3.5;
  plan.min_eigenvalue_before = 0.25;
  PlannedPose q;
  q.joints = {10, 20, 30, 40};
  q.pose = {200, -10, 30, 50};
  q.log_det_after = -1.5;
  q.min_eigenvalue_after = 0.5;
  plan.poses = {q, q};
  nlohmann::json j = ToJson(plan);
  EXPECT_EQ(j.at("format"), "grasp-calibration-plan/1");
  EXPECT_EQ(j.at("criterion"), "D-optimal (log det of the information)");
  EXPECT_EQ(j.at("poses")[0].at("joints_deg")[2], 30.0);
  EXPECT_EQ(j.at("poses")[0].at("dobot").at("r_deg"), 50.0);
  CalibrationPlan back = CalibrationPlanFromJson(j, "plan.json");
  ASSERT_EQ(back.poses.size(), 2u);
  EXPECT_DOUBLE_EQ(back.poses[1].joints.j3_deg, 30);
  EXPECT_DOUBLE_EQ(back.poses[1].pose.y_mm, -10);
  EXPECT_DOUBLE_EQ(back.min_eigenvalue_before, 0.25);
  j.erase("format");
  EXPECT_NO_THROW(CalibrationPlanFromJson(j, "plan.json"));  // written untagged before
  j["schema"] = "grasp-calibration-plan/1";
  EXPECT_NO_THROW(CalibrationPlanFromJson(j, "plan.json"));
  j["poses"][1].erase("dobot");
  try {
    CalibrationPlanFromJson(j, "plan.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("plan.json: /poses/1/dobot: missing"), std::string::npos) << e.what();
  }
}
}  // namespace
}  // namespace grasp::calibrate
