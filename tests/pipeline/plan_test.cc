// Planning refined grasps into targets and reading them back for execution: a grasp placed in front of the arm is
// planned with its waypoints at the right place, the refiner's verdicts become named rejections, and the targets
// reader takes the file as written (version under "format", or "schema" in older files).
#include <grasp/pipeline/plan.h>

#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include <grasp/pipeline/targets_io.h>
#include <grasp/refine/refiner.h>

namespace grasp::pipeline {
namespace {

using Eigen::Vector3d;

calibrate::HandEyeCalibration Calibration() {
  return calibrate::LoadCalibration(std::string(GRASP_SOURCE_DIR) + "/data/calibration/dobot_eye_to_hand.json");
}

// A top-down grasp at `base_mm` (the base frame), 15 mm above the table, as the refiner would report it.
Grasp3DRecord GraspAt(const calibrate::HandEyeCalibration& cal, const Vector3d& base_mm) {
  const Eigen::Isometry3d camera_from_base = cal.BaseFromCamera().inverse();
  refine::Grasp3D g;
  g.center_m = camera_from_base * (base_mm / 1000);
  g.closing_axis = camera_from_base.linear() * Vector3d::UnitY();
  g.approach = camera_from_base.linear() * Vector3d(0, 0, -1);
  g.opening_mm = 16;
  g.grasp_height_mm = 15;
  g.contact1_m = g.contact2_m = g.center_m;
  Grasp3DRecord r;
  r.feasible = r.force_closure = true;
  r.pose = g;
  r.quality = refine::GraspQuality{};
  r.quality->force_closure = true;
  return r;
}

PredictedGrasp With(const Grasp3DRecord& r) {
  PredictedGrasp g;
  g.rect = {320, 240, 0.2, 40, 20, 0.9};
  g.grasp3d = r;
  return g;
}

TEST(ToCameraGrasp, TheTableLiesTheGraspHeightBelowAlongTheApproach) {
  refine::Grasp3D g;
  g.center_m = {0.01, 0.02, 0.5};
  g.approach = Vector3d(0.1, 0, 1).normalized();
  g.closing_axis = {1, 0, 0};
  g.grasp_height_mm = 20;
  const kinematics::GraspPoseInCamera p = ToCameraGrasp(g);
  ASSERT_TRUE(p.table_in_camera);
  EXPECT_NEAR(p.table_in_camera->normal.dot(g.center_m) + p.table_in_camera->offset_m, 0.02, 1e-12);
  EXPECT_NEAR(p.table_in_camera->normal.dot(g.approach), -1, 1e-12);
  g.grasp_height_mm = std::nan("");
  EXPECT_FALSE(ToCameraGrasp(g).table_in_camera);
}

TEST(PlanTargets, PlansAReachableGraspAndNamesEveryRejection) {
  const calibrate::HandEyeCalibration cal = Calibration();
  const kinematics::PlanOptions opt = PlanOptionsFor(cal);
  const Vector3d at(250, 20, -40);
  Predictions p;
  ImagePredictions im;
  im.id = "pcd0100";
  Grasp3DRecord approx = GraspAt(cal, at);
  approx.approximate = true;
  Grasp3DRecord infeasible = GraspAt(cal, at);
  infeasible.feasible = false;
  infeasible.infeasible_reason = "too wide";
  im.grasps = {PredictedGrasp{}, With(approx), With(infeasible), With(GraspAt(cal, at))};
  im.grasps[0].rect = {1, 2, 0, 3, 4, 0.5};
  p.images.push_back(im);
  const Targets t = PlanTargets(p, cal, opt, true, "refined.json");
  ASSERT_EQ(t.images.size(), 1u);
  const TargetImage& ti = t.images[0];
  ASSERT_EQ(ti.grasps.size(), 4u);
  EXPECT_EQ(ti.grasps[0].reasons.at(0).code, "not_refined");
  EXPECT_FALSE(ti.grasps[0].plan);
  EXPECT_EQ(ti.grasps[1].reasons.at(0).code, "approximate_geometry");
  EXPECT_EQ(ti.grasps[2].reasons.at(0).code, "refiner_infeasible");
  EXPECT_EQ(ti.grasps[2].reasons.at(0).message, "the refiner: too wide");
  const TargetGrasp& g = ti.grasps[3];
  ASSERT_EQ(g.status(), TargetStatus::kPlanned) << g.reasons.at(0).message;
  ASSERT_TRUE(ti.best);
  EXPECT_EQ(*ti.best, 3u);
  EXPECT_NEAR((g.plan->center_in_base_mm - at).norm(), 0, 1e-6);
  EXPECT_EQ(t.summary.grasps, 4);
  EXPECT_EQ(t.summary.planned, 1);
  EXPECT_EQ(t.summary.images_with_a_plan, 1);
  EXPECT_EQ(t.summary.rejections.at("not_refined"), 1);

  // Written and read back for execution: only the planned grasp, with its waypoints.
  nlohmann::json j = ToJson(t);
  EXPECT_EQ(j.at("format"), kTargetsFormat);
  EXPECT_EQ(j.at("images")[0].at("grasps")[1].at("waypoints").size(), 0u);  // rejected: nothing to move to
  const Targets f = TargetsFromJson(j, "t.json");
  EXPECT_EQ(ToJson(f).dump(1), j.dump(1));  // the whole plan read back: written again, the same document
  ASSERT_EQ(f.images.size(), 1u);
  ASSERT_EQ(PlannedGrasps(f.images[0]).size(), 1u);
  const PlannedGrasp pg = PlannedGrasps(f.images[0])[0];
  EXPECT_EQ(pg.index, 3);
  ASSERT_EQ(pg.waypoints.size(), g.plan->waypoints.size());
  for (size_t i = 0; i < pg.waypoints.size(); ++i) {
    EXPECT_EQ(pg.waypoints[i].name, g.plan->waypoints[i].name);
    EXPECT_EQ(pg.waypoints[i].pose.z_mm, g.plan->waypoints[i].pose.z_mm);
    EXPECT_EQ(pg.waypoints[i].joints.j2_deg, g.plan->waypoints[i].joints.j2_deg);
  }
  EXPECT_EQ(pg.fingers_above_table_mm, g.plan->fingers_above_table_mm);
  EXPECT_EQ(f.options.table_clearance_mm, opt.table_clearance_mm);
  EXPECT_EQ(f.options.workspace.radius_max_mm, opt.workspace.radius_max_mm);
  EXPECT_NE(FormatPlanSummary(t, 5).find("planned 1 of 4 grasps"), std::string::npos);

  // An older file names its version "schema"; a wrong version is refused naming the key.
  j.erase("format");
  j["schema"] = kTargetsFormat;
  EXPECT_EQ(PlannedGrasps(TargetsFromJson(j, "t.json").images[0]).size(), 1u);
  j["schema"] = "grasp-targets/0";
  try {
    TargetsFromJson(j, "t.json");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("t.json: /schema"), std::string::npos) << e.what();
  }
  j.erase("schema");
  EXPECT_THROW(TargetsFromJson(j, "t.json"), InputError);
}

// A refined-grasps file records its gripper: plan takes it, and refuses another one naming both files and the
// dimensions that differ; a file without one (a detector's, or one written before the record) plans for --gripper or
// the default.
TEST(GripperForPlan, TheRefinementsGripperOrARefusalNamingBoth) {
  Predictions refined;
  GripperModel wide;
  wide.max_opening_m = 0.085;
  EXPECT_EQ(GripperForPlan(refined, std::nullopt, "r.json", ""), GripperModel{});
  EXPECT_EQ(GripperForPlan(refined, wide, "r.json", "wide.json"), wide);
  refined.gripper = wide;
  EXPECT_EQ(GripperForPlan(refined, std::nullopt, "r.json", ""), wide);
  EXPECT_EQ(GripperForPlan(refined, wide, "r.json", "wide.json"), wide);
  try {
    GripperForPlan(refined, GripperModel{}, "r.json", "dobot.json");
    ADD_FAILURE() << "another gripper was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("dobot.json: not the gripper the grasps of r.json were refined for"), std::string::npos) << m;
    EXPECT_NE(m.find("max_opening_m 0.085 / 0.0275"), std::string::npos) << m;
  }
}

TEST(RankForceClosureFirst, ForceClosureAheadOrderKept) {
  const calibrate::HandEyeCalibration cal = Calibration();
  Grasp3DRecord no = GraspAt(cal, Vector3d(250, 0, -40));
  no.force_closure = false;
  Predictions p;
  ImagePredictions im;
  im.grasps = {With(no), With(GraspAt(cal, Vector3d(250, 0, -40))), PredictedGrasp{},
               With(GraspAt(cal, Vector3d(250, 0, -40)))};
  for (size_t i = 0; i < im.grasps.size(); ++i) im.grasps[i].rect.score = static_cast<double>(i);
  p.images.push_back(im);
  RankForceClosureFirst(&p);
  std::vector<double> order;
  for (const auto& g : p.images[0].grasps) order.push_back(g.rect.score);
  EXPECT_EQ(order, (std::vector<double>{1, 3, 0, 2}));
}

}  // namespace
}  // namespace grasp::pipeline
