// The targets file round trip: the Targets `grasp plan` writes are what `grasp execute` reads back, every field the
// file holds equal (options, images, grasps, reasons, rectangles, plans, waypoints; the summary and each image's best
// recomputed to the written ones); and the reader refuses a grasp whose status and reasons disagree, a yaw choice
// that is not one of its two choices and a table that is neither the words nor a plane.
#include <grasp/pipeline/targets_io.h>

#include <gtest/gtest.h>

#include <grasp/core/io_util.h>
#include "tests/test_util.h"

namespace grasp::pipeline {
namespace {

kinematics::GraspPlan PlanAt(double x_mm, int yaw_choice, bool with_waypoints) {
  kinematics::GraspPlan p;
  p.executable = with_waypoints;
  p.center_in_base_mm = {x_mm, -30.25, 10.5};
  p.approach_in_base = Eigen::Vector3d(0.01, -0.02, -1).normalized();
  p.closing_axis_in_base = Eigen::Vector3d(1, 0.1, 0.001).normalized();
  p.approach_tilt_deg = 1.28;
  p.closing_axis_tilt_deg = 0.057;
  p.yaw_choices_deg[0] = 20.125, p.yaw_choices_deg[1] = kinematics::WrapDeg(20.125 + 180);
  p.yaw_choice = yaw_choice;
  p.max_opening_mm = 27.5, p.object_width_mm = 15.3, p.side_margin_mm = -1.75;
  if (with_waypoints) {
    p.fingers_above_table_mm = 3.125;
    p.waypoints = {{"pre_grasp", "open", {x_mm, -30, 50, 20}, {-7.8, 20, 40, 27.8}},
                   {"grasp", "close", {x_mm, -30, 10, 20}, {-7.8, 25, 50, 27.8}},
                   {"lift", "closed", {x_mm, -30, 50, 20}, {-7.8, 20, 40, 27.8}}};
  }
  return p;
}

// Everything the format holds, none of it at its default.
Targets EveryField() {
  Targets t;
  t.calibration = "cal.json";
  t.refined = "refined.json";
  kinematics::PlanOptions& o = t.options;
  o.max_approach_tilt_deg = 12.5, o.max_closing_axis_tilt_deg = 7.25;
  o.pre_grasp_height_mm = 45, o.lift_height_mm = 35.5, o.table_clearance_mm = 0.5;
  o.table_in_base = Plane{Eigen::Vector3d(0.01, 0.02, 1).normalized(), 0.0615};
  o.gripper.max_opening_m = 0.09, o.gripper.clearance_m = 0.003;
  o.gripper_closing_angle_deg = -3.5;
  o.workspace.radius_min_mm = 90, o.workspace.radius_max_mm = 340, o.workspace.z_min_mm = -120;
  o.arm.tool_offset_x_mm = 1.5, o.arm.tool_offset_z_mm = -2.25;
  t.require_force_closure = false;
  TargetImage a;
  a.id = "pcd0100";
  TargetGrasp not_refined;
  not_refined.index = 0;
  not_refined.rect = {320.5, 240.25, 0.3, 50, 20, -0.8};
  not_refined.reasons = {{"not_refined", "no grasp3d: run grasp refine first"}};
  TargetGrasp too_wide = not_refined;
  too_wide.index = 1;
  too_wide.plan = PlanAt(230, 1, false);
  too_wide.reasons = {{"refiner_infeasible", "the refiner: too wide"}, {"object_too_wide", "15.3 mm of 27.5"}};
  TargetGrasp planned = not_refined;
  planned.index = 4;
  planned.plan = PlanAt(220, 0, true);
  planned.reasons.clear();
  TargetGrasp no_choice = planned;  // planned, without a yaw choice or a table height (a hand-made file)
  no_choice.index = 6;
  no_choice.plan->yaw_choice = -1;
  no_choice.plan->fingers_above_table_mm.reset();
  a.grasps = {not_refined, too_wide, planned, no_choice};
  a.best = 2;
  TargetImage b;
  b.id = "pcd0101";
  t.images = {a, b};
  t.summary = Summarize(t.images);
  return t;
}

void ExpectSamePlans(const kinematics::GraspPlan& a, const kinematics::GraspPlan& b) {
  EXPECT_EQ(a.center_in_base_mm, b.center_in_base_mm);
  EXPECT_EQ(a.approach_in_base, b.approach_in_base);
  EXPECT_EQ(a.closing_axis_in_base, b.closing_axis_in_base);
  EXPECT_EQ(a.approach_tilt_deg, b.approach_tilt_deg);
  EXPECT_EQ(a.closing_axis_tilt_deg, b.closing_axis_tilt_deg);
  EXPECT_EQ(a.yaw_choices_deg[0], b.yaw_choices_deg[0]);
  EXPECT_EQ(a.yaw_choices_deg[1], b.yaw_choices_deg[1]);
  EXPECT_EQ(a.yaw_choice, b.yaw_choice);
  EXPECT_EQ(a.max_opening_mm, b.max_opening_mm);
  EXPECT_EQ(a.object_width_mm, b.object_width_mm);
  EXPECT_EQ(a.side_margin_mm, b.side_margin_mm);
  EXPECT_EQ(a.fingers_above_table_mm, b.fingers_above_table_mm);
  ASSERT_EQ(a.waypoints.size(), b.waypoints.size());
  for (size_t i = 0; i < a.waypoints.size(); ++i) {
    const kinematics::Waypoint &x = a.waypoints[i], &y = b.waypoints[i];
    EXPECT_EQ(x.name, y.name);
    EXPECT_EQ(x.gripper, y.gripper);
    EXPECT_EQ(x.pose.x_mm, y.pose.x_mm);
    EXPECT_EQ(x.pose.y_mm, y.pose.y_mm);
    EXPECT_EQ(x.pose.z_mm, y.pose.z_mm);
    EXPECT_EQ(x.pose.r_deg, y.pose.r_deg);
    EXPECT_EQ(x.joints.j1_deg, y.joints.j1_deg);
    EXPECT_EQ(x.joints.j2_deg, y.joints.j2_deg);
    EXPECT_EQ(x.joints.j3_deg, y.joints.j3_deg);
    EXPECT_EQ(x.joints.j4_deg, y.joints.j4_deg);
  }
}

TEST(TargetsIo, WhatIsWrittenIsReadBackEqual) {
  const Targets t = EveryField();
  test::TempDir dir;
  const std::string path = (dir / "t.json").string();
  SaveTargets(path, t);
  const Targets r = LoadTargets(path);
  EXPECT_EQ(r.path, path);
  EXPECT_EQ(r.calibration, t.calibration);
  EXPECT_EQ(r.refined, t.refined);
  EXPECT_EQ(r.require_force_closure, t.require_force_closure);
  const kinematics::PlanOptions &a = r.options, &b = t.options;
  EXPECT_EQ(a.max_approach_tilt_deg, b.max_approach_tilt_deg);
  EXPECT_EQ(a.max_closing_axis_tilt_deg, b.max_closing_axis_tilt_deg);
  EXPECT_EQ(a.pre_grasp_height_mm, b.pre_grasp_height_mm);
  EXPECT_EQ(a.lift_height_mm, b.lift_height_mm);
  EXPECT_EQ(a.table_clearance_mm, b.table_clearance_mm);
  ASSERT_TRUE(a.table_in_base);
  EXPECT_EQ(a.table_in_base->normal, b.table_in_base->normal);
  EXPECT_EQ(a.table_in_base->offset_m, b.table_in_base->offset_m);
  EXPECT_EQ(a.gripper, b.gripper);
  EXPECT_EQ(a.gripper_closing_angle_deg, b.gripper_closing_angle_deg);
  EXPECT_EQ(a.workspace.radius_min_mm, b.workspace.radius_min_mm);
  EXPECT_EQ(a.workspace.radius_max_mm, b.workspace.radius_max_mm);
  EXPECT_EQ(a.workspace.z_min_mm, b.workspace.z_min_mm);
  EXPECT_EQ(a.workspace.z_max_mm, b.workspace.z_max_mm);
  EXPECT_EQ(a.arm.tool_offset_x_mm, b.arm.tool_offset_x_mm);
  EXPECT_EQ(a.arm.tool_offset_z_mm, b.arm.tool_offset_z_mm);
  ASSERT_EQ(r.images.size(), t.images.size());
  for (size_t i = 0; i < t.images.size(); ++i) {
    const TargetImage &x = r.images[i], &y = t.images[i];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.best, y.best);
    ASSERT_EQ(x.grasps.size(), y.grasps.size());
    for (size_t k = 0; k < y.grasps.size(); ++k) {
      const TargetGrasp &g = x.grasps[k], &h = y.grasps[k];
      SCOPED_TRACE("image " + y.id + " grasp " + std::to_string(k));
      EXPECT_EQ(g.index, h.index);
      EXPECT_EQ(g.status(), h.status());
      ASSERT_EQ(g.reasons.size(), h.reasons.size());
      for (size_t n = 0; n < h.reasons.size(); ++n) {
        EXPECT_EQ(g.reasons[n].code, h.reasons[n].code);
        EXPECT_EQ(g.reasons[n].message, h.reasons[n].message);
      }
      EXPECT_EQ(g.rect.x, h.rect.x);
      EXPECT_EQ(g.rect.y, h.rect.y);
      EXPECT_EQ(g.rect.theta, h.rect.theta);
      EXPECT_EQ(g.rect.w, h.rect.w);
      EXPECT_EQ(g.rect.h, h.rect.h);
      EXPECT_EQ(g.rect.score, h.rect.score);
      ASSERT_EQ(g.plan.has_value(), h.plan.has_value());
      if (h.plan) {
        ExpectSamePlans(*g.plan, *h.plan);
        EXPECT_EQ(g.plan->executable, h.status() == TargetStatus::kPlanned);
      }
    }
  }
  const TargetsSummary &s = r.summary, &u = t.summary;
  EXPECT_EQ(s.images, u.images);
  EXPECT_EQ(s.grasps, u.grasps);
  EXPECT_EQ(s.planned, u.planned);
  EXPECT_EQ(s.images_with_a_plan, u.images_with_a_plan);
  EXPECT_EQ(s.rejections, u.rejections);
  // And as a document: written again, the same file.
  EXPECT_EQ(ToJson(r).dump(1), ToJson(t).dump(1));
  // Execution's view is the same from the written and the read targets.
  ASSERT_EQ(PlannedGrasps(r.images[0]).size(), 2u);
  EXPECT_EQ(PlannedGrasps(r.images[0])[0].index, 4);
  EXPECT_EQ(PlannedGrasps(r.images[0])[1].fingers_above_table_mm, std::nullopt);
}

TEST(TargetsIo, WithoutATablePlaneTheWordsSayIt) {
  Targets t = EveryField();
  t.options.table_in_base.reset();
  const nlohmann::json j = ToJson(t);
  EXPECT_EQ(j.at("options").at("table"), "measured with each grasp");
  EXPECT_FALSE(TargetsFromJson(j, "t.json").options.table_in_base);
}

// The message of reading `j`, "" when it is read.
std::string Refusal(const nlohmann::json& j) {
  try {
    TargetsFromJson(j, "t.json");
    return "";
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(TargetsIo, RefusesWhatNoPlanWrites) {
  const nlohmann::json j = ToJson(EveryField());
  nlohmann::json k = j;
  k["images"][0]["grasps"][0]["reasons"] = nlohmann::json::array();  // rejected without a reason
  EXPECT_EQ(Refusal(k), "t.json: /images/0/grasps/0/status: rejected, yet no reasons are given");
  k = j;
  k["images"][0]["grasps"][2]["reasons"] = j["images"][0]["grasps"][0]["reasons"];  // planned, with a reason
  EXPECT_EQ(Refusal(k), "t.json: /images/0/grasps/2/reasons: must be empty when the status is planned");
  k = j;
  k["images"][0]["grasps"][2]["tool_r_deg"] = 21;
  EXPECT_EQ(Refusal(k), "t.json: /images/0/grasps/2/tool_r_deg: must be one of tool_r_choices_deg or null");
  k = j;
  k["images"][0]["grasps"][2]["tool_r_choices_deg"][1] = 30;
  EXPECT_EQ(Refusal(k), "t.json: /images/0/grasps/2/tool_r_choices_deg: must be [r, r + 180] (degrees)");
  k = j;
  k["images"][0]["grasps"][2].erase("tool_r_choices_deg");
  EXPECT_EQ(Refusal(k), "t.json: /images/0/grasps/2/tool_r_choices_deg: missing");
  k = j;
  k["options"]["table"] = {{"normal", {1, 0, 0}}, {"offset_m", 0}};
  EXPECT_EQ(Refusal(k), "t.json: /options/table/normal: must be a unit vector within 60 deg of vertical");
  k["options"]["table"] = {{"offset_m", 0}};
  EXPECT_NE(Refusal(k).find("t.json: /options/table: must be \"measured with each grasp\" or"), std::string::npos);
  k["options"]["table"] = "measured";
  EXPECT_EQ(Refusal(k).rfind("t.json: /options/table: ", 0), 0u);
  // What execution does not need is optional: a grasp without its rectangle is read (with the default one).
  k = j;
  k["images"][0]["grasps"][0].erase("rect");
  EXPECT_EQ(Refusal(k), "");
  EXPECT_FALSE(TargetsFromJson(k, "t.json").images[0].grasps[0].plan);
}

}  // namespace
}  // namespace grasp::pipeline
