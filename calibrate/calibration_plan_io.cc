// The plan file grasp-calibration-plan/1 (calibration_plan_io.h): every pose with its joints, the Dobot pose and
// the information it adds.
#include <grasp/calibrate/calibration_plan_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>

namespace grasp::calibrate {

namespace {
constexpr const char* kPlanFormat = "grasp-calibration-plan/1";

}  // namespace

nlohmann::json ToJson(const CalibrationPlan& plan) {
  nlohmann::json poses = nlohmann::json::array();
  for (const auto& q : plan.poses)
    poses.push_back(
        {{"joints_deg", {q.joints.j1_deg, q.joints.j2_deg, q.joints.j3_deg, q.joints.j4_deg}},
         {"dobot", {{"x_mm", q.pose.x_mm}, {"y_mm", q.pose.y_mm}, {"z_mm", q.pose.z_mm}, {"r_deg", q.pose.r_deg}}},
         {"log_det_after", q.log_det_after},
         {"min_eigenvalue_after", q.min_eigenvalue_after}});
  return {{"format", kPlanFormat},
          {"criterion", "D-optimal (log det of the information)"},
          {"log_det_before", plan.log_det_before},
          {"min_eigenvalue_before", plan.min_eigenvalue_before},
          {"poses", poses}};
}

CalibrationPlan CalibrationPlanFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object({"format", "schema", "criterion", "log_det_before", "min_eigenvalue_before", "poses"});
  CheckFormatTag(json, kPlanFormat, where, Untagged::kAccepted);
  CalibrationPlan plan;
  // Report values: a log-determinant has either sign (and no information matrix has one of a million), an
  // eigenvalue any size.
  const NumberRange log_det = NumberRange::Any(1e6), report = NumberRange::Any(1e300);
  plan.log_det_before = j["log_det_before"].Number(log_det);
  plan.min_eigenvalue_before = j["min_eigenvalue_before"].Number(report);
  for (const JsonIn& q : j["poses"].Items()) {
    q.Object({"joints_deg", "dobot", "log_det_after", "min_eigenvalue_after"});
    PlannedPose pp;
    const std::vector<double> a = q["joints_deg"].Numbers(4, NumberRange::Closed(-360, 360), "[j1, j2, j3, j4]");
    pp.joints = {a[0], a[1], a[2], a[3]};
    const JsonIn d = q["dobot"];
    d.Object({"x_mm", "y_mm", "z_mm", "r_deg"});
    const NumberRange mm = NumberRange::Any(1e4);
    pp.pose = {d["x_mm"].Number(mm), d["y_mm"].Number(mm), d["z_mm"].Number(mm),
               d["r_deg"].Number(NumberRange::Closed(-360, 360))};
    pp.log_det_after = q["log_det_after"].Number(log_det);
    pp.min_eigenvalue_after = q["min_eigenvalue_after"].Number(report);
    plan.poses.push_back(pp);
  }
  return plan;
}

}  // namespace grasp::calibrate
