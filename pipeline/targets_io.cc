// The targets file's JSON (targets_io.h): every grasp's plan or rejection, the options and the summary written;
// the planned grasps' waypoints and the checks' settings read back, every value checked.
#include <grasp/pipeline/targets_io.h>

#include <vector>

#include <nlohmann/json.hpp>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::pipeline {

namespace {

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The plan's fields of a target grasp; waypoints only when it is planned (a plan the refiner's verdict rejects
// keeps what was measured but moves nothing).
nlohmann::json PlanJson(const kinematics::GraspPlan& p, bool planned) {
  nlohmann::json wps = nlohmann::json::array();
  if (planned)
    for (const auto& w : p.waypoints)
      wps.push_back({{"name", w.name},
                     {"gripper", w.gripper},
                     {"x_mm", w.pose.x_mm},
                     {"y_mm", w.pose.y_mm},
                     {"z_mm", w.pose.z_mm},
                     {"r_deg", w.pose.r_deg},
                     {"j1_deg", w.joints.j1_deg},
                     {"j2_deg", w.joints.j2_deg},
                     {"j3_deg", w.joints.j3_deg},
                     {"j4_deg", w.joints.j4_deg}});
  return {{"in_base",
           {{"center_mm", Vec3(p.center_in_base_mm)},
            {"approach", Vec3(p.approach_in_base)},
            {"closing_axis", Vec3(p.closing_axis_in_base)},
            {"approach_tilt_deg", p.approach_tilt_deg},
            {"closing_axis_tilt_deg", p.closing_axis_tilt_deg}}},
          {"tool_r_choices_deg", {p.yaw_choices_deg[0], p.yaw_choices_deg[1]}},
          {"tool_r_deg", p.yaw_choice >= 0 ? nlohmann::json(p.yaw_choices_deg[p.yaw_choice]) : nlohmann::json()},
          {"gripper",
           {{"max_opening_mm", p.max_opening_mm},
            {"object_width_mm", p.object_width_mm},
            {"side_margin_mm", p.side_margin_mm},
            {"command",
             "pneumatic: open before the descent, close at the grasp until the jaws meet the object "
             "(the opening is checked, not commanded)"}}},
          {"fingers_above_table_mm",
           p.fingers_above_table_mm ? nlohmann::json(*p.fingers_above_table_mm) : nlohmann::json()},
          {"waypoints", wps}};
}

nlohmann::json OptionsJson(const kinematics::PlanOptions& opt, bool require_force_closure) {
  return {{"max_approach_tilt_deg", opt.max_approach_tilt_deg},
          {"max_closing_axis_tilt_deg", opt.max_closing_axis_tilt_deg},
          {"pre_grasp_height_mm", opt.pre_grasp_height_mm},
          {"lift_height_mm", opt.lift_height_mm},
          {"table_clearance_mm", opt.table_clearance_mm},
          {"table", opt.table_in_base ? nlohmann::json({{"normal", Vec3(opt.table_in_base->normal)},
                                                        {"offset_m", opt.table_in_base->offset_m}})
                                      : nlohmann::json("measured with each grasp")},
          {"require_force_closure", require_force_closure},
          {"gripper", ToJson(opt.gripper)},
          {"gripper_closing_angle_deg", opt.gripper_closing_angle_deg},
          {"workspace",
           {{"radius_min_mm", opt.workspace.radius_min_mm},
            {"radius_max_mm", opt.workspace.radius_max_mm},
            {"z_min_mm", opt.workspace.z_min_mm},
            {"z_max_mm", opt.workspace.z_max_mm}}},
          {"arm", calibrate::DobotGeometryToJson(opt.arm)}};
}

}  // namespace

nlohmann::json ToJson(const Targets& t) {
  nlohmann::json images = nlohmann::json::array();
  for (const TargetImage& im : t.images) {
    nlohmann::json list = nlohmann::json::array();
    for (const TargetGrasp& g : im.grasps) {
      const GraspRect& r = g.rect;
      nlohmann::json out = {
          {"index", g.index},
          {"rect", {{"x", r.x}, {"y", r.y}, {"theta", r.theta}, {"w", r.w}, {"h", r.h}, {"score", r.score}}}};
      if (g.plan) out.update(PlanJson(*g.plan, g.reasons.empty()));
      nlohmann::json rj = nlohmann::json::array();
      for (const auto& x : g.reasons) rj.push_back({{"code", x.code}, {"message", x.message}});
      out["status"] = ToString(g.status());
      out["reasons"] = rj;
      list.push_back(out);
    }
    images.push_back(
        {{"id", im.id}, {"best", im.best ? nlohmann::json(*im.best) : nlohmann::json()}, {"grasps", list}});
  }
  const TargetsSummary& s = t.summary;
  nlohmann::json j = {
      {"format", kTargetsFormat},
      {"frame",
       "the Dobot's base frame as the firmware reports it: x, y, z of the tool point in mm, r = J1 + J4 "
       "and the joints in degrees, J3 in the firmware's absolute convention"},
      {"options", OptionsJson(t.options, t.require_force_closure)},
      {"images", images},
      {"summary",
       {{"images", s.images},
        {"grasps", s.grasps},
        {"planned", s.planned},
        {"rejected", s.grasps - s.planned},
        {"images_with_a_plan", s.images_with_a_plan},
        {"rejections", s.rejections}}}};
  if (!t.calibration.empty()) j["calibration"] = t.calibration;
  if (!t.refined.empty()) j["refined"] = t.refined;
  return j;
}

void SaveTargets(const std::filesystem::path& path, const Targets& t) {
  WriteFileAtomic(path, ToJson(t).dump(1) + "\n");
}

TargetsFile LoadTargets(const std::string& path) { return TargetsFromJson(ReadJsonFile(path), path); }

TargetsFile TargetsFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  // Every key this format documents; those execution does not need (the frame's words, the summary, a grasp's
  // rectangle, reasons and measurements) are for people and are not read.
  j.Object({"format", "schema", "calibration", "refined", "frame", "options", "images", "summary"});
  CheckFormatTag(json, kTargetsFormat, where);
  TargetsFile t;
  t.path = where.source();
  // Millimetres in the Dobot's base frame (either sign; 10 m is no Dobot's reach), angles in degrees.
  const NumberRange mm = NumberRange::Any(1e4), degrees = NumberRange::Closed(-360, 360);
  if (const auto o = j.Find("options")) {
    o->Object({"max_approach_tilt_deg", "max_closing_axis_tilt_deg", "pre_grasp_height_mm", "lift_height_mm",
               "table_clearance_mm", "table", "require_force_closure", "gripper", "gripper_closing_angle_deg",
               "workspace", "arm"});
    if (const auto a = o->Find("arm")) t.arm = calibrate::DobotGeometryFromJson(*a);
    if (const auto w = o->Find("workspace")) {
      w->Object({"radius_min_mm", "radius_max_mm", "z_min_mm", "z_max_mm"});
      kinematics::Workspace& ws = t.workspace;
      ws.radius_min_mm = (*w)["radius_min_mm"].Number(NumberRange::NonNegative(1e4));
      ws.radius_max_mm = (*w)["radius_max_mm"].Number({ws.radius_min_mm, 1e4, true, false});
      ws.z_min_mm = (*w)["z_min_mm"].Number(mm);
      ws.z_max_mm = (*w)["z_max_mm"].Number({ws.z_min_mm, 1e4, true, false});
    }
    // 0: the fingers may touch the table; below it they would press into it.
    o->Get("table_clearance_mm", &t.table_clearance_mm, NumberRange::NonNegative(1e3));
  }
  for (const JsonIn& im : j["images"].Items()) {
    im.Object({"id", "best", "grasps"});
    TargetsFile::Image out;
    out.id = im["id"].String();
    const std::vector<JsonIn> grasps = im["grasps"].Items();
    for (size_t k = 0; k < grasps.size(); ++k) {
      const JsonIn& g = grasps[k];
      g.Object({"index", "status", "reasons", "rect", "in_base", "tool_r_choices_deg", "tool_r_deg", "gripper",
                "fingers_above_table_mm", "waypoints"});
      if (g["status"].OneOf({"planned", "rejected"}) != ToString(TargetStatus::kPlanned)) continue;
      PlannedGrasp p;
      p.image_id = out.id;
      p.index = static_cast<int>(k);
      g.Get("index", &p.index, NumberRange::NonNegative());
      if (const auto f = g.Find("fingers_above_table_mm"); f && !f->IsNull()) p.fingers_above_table_mm = f->Number(mm);
      const std::vector<JsonIn> wps = g["waypoints"].Items();
      if (wps.empty()) g["waypoints"].Fail("a planned grasp without waypoints");
      for (const JsonIn& x : wps) {
        x.Object({"name", "gripper", "x_mm", "y_mm", "z_mm", "r_deg", "j1_deg", "j2_deg", "j3_deg", "j4_deg"});
        kinematics::Waypoint wp;
        wp.name = x["name"].String();
        wp.gripper = x["gripper"].OneOf({"open", "close", "closed"});
        wp.pose = {x["x_mm"].Number(mm), x["y_mm"].Number(mm), x["z_mm"].Number(mm), x["r_deg"].Number(degrees)};
        wp.joints = {x["j1_deg"].Number(degrees), x["j2_deg"].Number(degrees), x["j3_deg"].Number(degrees),
                     x["j4_deg"].Number(degrees)};
        p.waypoints.push_back(wp);
      }
      out.planned.push_back(p);
    }
    t.images.push_back(out);
  }
  return t;
}

}  // namespace grasp::pipeline
