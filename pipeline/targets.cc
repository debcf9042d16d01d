#include <grasp/pipeline/targets.h>

#include <cmath>
#include <iomanip>
#include <sstream>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::pipeline {

namespace {

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// The plan's fields of a target grasp; waypoints only when it is planned (a plan the refiner's verdict rejects
// keeps what was measured but moves nothing).
nlohmann::json PlanJson(const calib::GraspPlan& p, bool planned) {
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
            {"command", "pneumatic: open before the descent, close at the grasp until the jaws meet the object "
                        "(the opening is checked, not commanded)"}}},
          {"fingers_above_table_mm",
           p.fingers_above_table_mm ? nlohmann::json(*p.fingers_above_table_mm) : nlohmann::json()},
          {"waypoints", wps}};
}

nlohmann::json OptionsJson(const calib::PlanOptions& opt, bool require_force_closure) {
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
          {"arm", calib::DobotGeometryToJson(opt.arm)}};
}

double Number(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_number()) throw InputError(where + "/" + key + ": expected a number");
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw InputError(where + "/" + key + ": not finite");
  return v;
}

std::string String(const nlohmann::json& j, const char* key, const std::string& where) {
  const auto it = j.find(key);
  if (it == j.end() || !it->is_string()) throw InputError(where + "/" + key + ": expected a string");
  return it->get<std::string>();
}

}  // namespace

std::string ToString(TargetStatus s) { return s == TargetStatus::kPlanned ? "planned" : "rejected"; }

nlohmann::json ToJson(const Targets& t) {
  nlohmann::json images = nlohmann::json::array();
  for (const TargetImage& im : t.images) {
    nlohmann::json list = nlohmann::json::array();
    for (const TargetGrasp& g : im.grasps) {
      const GraspRect& r = g.rect;
      nlohmann::json out = {{"index", g.index},
                            {"rect", {{"x", r.x}, {"y", r.y}, {"theta", r.theta}, {"w", r.w}, {"h", r.h}, {"score", r.score}}}};
      if (g.plan) out.update(PlanJson(*g.plan, g.reasons.empty()));
      nlohmann::json rj = nlohmann::json::array();
      for (const auto& x : g.reasons) rj.push_back({{"code", x.code}, {"message", x.message}});
      out["status"] = ToString(g.status());
      out["reasons"] = rj;
      list.push_back(out);
    }
    images.push_back({{"id", im.id}, {"best", im.best ? nlohmann::json(*im.best) : nlohmann::json()}, {"grasps", list}});
  }
  const TargetsSummary& s = t.summary;
  nlohmann::json j = {
      {"format", kTargetsFormat},
      {"frame", "the Dobot's base frame as the firmware reports it: x, y, z of the tool point in mm, r = J1 + J4 "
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

std::string FormatPlanSummary(const Targets& t, size_t max_images) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  const TargetsSummary& s = t.summary;
  os << "planned " << s.planned << " of " << s.grasps << " grasps; " << s.images_with_a_plan << " of " << s.images
     << " images have one";
  if (!s.rejections.empty()) {
    os << "; rejections:";
    for (const auto& [code, n] : s.rejections) os << " " << code << " " << n;
  }
  os << "\n";
  size_t shown = 0;
  for (const TargetImage& im : t.images) {
    if (shown++ >= max_images) {
      os << "  ... (" << t.images.size() - max_images << " more images)\n";
      break;
    }
    os << "  " << im.id << ": ";
    if (!im.best) {
      std::string why = "no grasp";
      if (!im.grasps.empty() && !im.grasps[0].reasons.empty()) why = "first grasp: " + im.grasps[0].reasons[0].message;
      os << "nothing to execute (" << why << ")\n";
      continue;
    }
    const TargetGrasp& g = im.grasps[*im.best];
    if (!g.plan || g.plan->waypoints.size() < 2) {  // planned without a 3-D grasp: nothing to show
      os << "grasp #" << g.index << " (no waypoints)\n";
      continue;
    }
    const calib::Waypoint& w = g.plan->waypoints[1];
    os << "grasp #" << g.index << " at (" << w.pose.x_mm << ", " << w.pose.y_mm << ", " << w.pose.z_mm << ") mm, r "
       << w.pose.r_deg << " deg; J1..J4 " << w.joints.j1_deg << " " << w.joints.j2_deg << " " << w.joints.j3_deg
       << " " << w.joints.j4_deg << " deg; object " << g.plan->object_width_mm << " mm of " << g.plan->max_opening_mm
       << "\n";
  }
  return os.str();
}

TargetsFile LoadTargets(const std::string& path) { return TargetsFromJson(ReadJsonFile(path), path); }

TargetsFile TargetsFromJson(const nlohmann::json& j, const std::string& path) {
  TargetsFile t;
  t.path = path;
  if (!j.is_object()) throw InputError(path + ": not a targets file (a JSON object expected)");
  const char* key = j.contains("format") || !j.contains("schema") ? "format" : "schema";
  const std::string fmt = j.value(key, std::string());
  if (fmt != kTargetsFormat)
    throw InputError(path + ": /" + key + " is \"" + fmt + "\", expected \"" + kTargetsFormat + "\" (written by grasp plan)");
  if (j.contains("options")) {
    const nlohmann::json& o = j.at("options");
    if (!o.is_object()) throw InputError(path + ": /options: expected an object");
    if (o.contains("arm")) t.arm = calib::DobotGeometryFromJson(o.at("arm"), path + ": /options/arm");
    if (o.contains("workspace")) {
      const nlohmann::json& w = o.at("workspace");
      const std::string at = path + ": /options/workspace";
      t.workspace.radius_min_mm = Number(w, "radius_min_mm", at);
      t.workspace.radius_max_mm = Number(w, "radius_max_mm", at);
      t.workspace.z_min_mm = Number(w, "z_min_mm", at);
      t.workspace.z_max_mm = Number(w, "z_max_mm", at);
    }
    if (o.contains("table_clearance_mm")) t.table_clearance_mm = Number(o, "table_clearance_mm", path + ": /options");
  }
  if (!j.contains("images") || !j.at("images").is_array()) throw InputError(path + ": /images: expected an array");
  const nlohmann::json& images = j.at("images");
  for (size_t i = 0; i < images.size(); ++i) {
    const std::string wi = path + ": /images/" + std::to_string(i);
    const nlohmann::json& im = images[i];
    if (!im.is_object()) throw InputError(wi + ": expected an object");
    TargetsFile::Image out;
    out.id = String(im, "id", wi);
    if (!im.contains("grasps") || !im.at("grasps").is_array()) throw InputError(wi + "/grasps: expected an array");
    const nlohmann::json& grasps = im.at("grasps");
    for (size_t k = 0; k < grasps.size(); ++k) {
      const std::string wg = wi + "/grasps/" + std::to_string(k);
      const nlohmann::json& g = grasps[k];
      if (!g.is_object()) throw InputError(wg + ": expected an object");
      if (String(g, "status", wg) != ToString(TargetStatus::kPlanned)) continue;
      PlannedGrasp p;
      p.image_id = out.id;
      p.index = g.contains("index") && g.at("index").is_number_integer() ? g.at("index").get<int>()
                                                                         : static_cast<int>(k);
      if (g.contains("fingers_above_table_mm") && g.at("fingers_above_table_mm").is_number())
        p.fingers_above_table_mm = g.at("fingers_above_table_mm").get<double>();
      if (!g.contains("waypoints") || !g.at("waypoints").is_array())
        throw InputError(wg + "/waypoints: expected an array (a planned grasp has its waypoints)");
      const nlohmann::json& wps = g.at("waypoints");
      for (size_t w = 0; w < wps.size(); ++w) {
        const std::string ww = wg + "/waypoints/" + std::to_string(w);
        const nlohmann::json& x = wps[w];
        if (!x.is_object()) throw InputError(ww + ": expected an object");
        calib::Waypoint wp;
        wp.name = String(x, "name", ww);
        wp.gripper = String(x, "gripper", ww);
        if (wp.gripper != "open" && wp.gripper != "close" && wp.gripper != "closed")
          throw InputError(ww + "/gripper: \"" + wp.gripper + "\" is not open, close or closed");
        wp.pose = {Number(x, "x_mm", ww), Number(x, "y_mm", ww), Number(x, "z_mm", ww), Number(x, "r_deg", ww)};
        wp.joints = {Number(x, "j1_deg", ww), Number(x, "j2_deg", ww), Number(x, "j3_deg", ww),
                     Number(x, "j4_deg", ww)};
        p.waypoints.push_back(wp);
      }
      if (p.waypoints.empty()) throw InputError(wg + "/waypoints: a planned grasp without waypoints");
      out.planned.push_back(p);
    }
    t.images.push_back(out);
  }
  return t;
}

}  // namespace grasp::pipeline
