// grasp plan: refined 3-D grasps (camera frame) -> Dobot Magician joint targets through an eye-to-hand calibration.
//
// Output (`grasp-targets/1`, written atomically):
//   {"format": "grasp-targets/1", "calibration": path, "refined": path,
//    "frame": words on the units,
//    "options": {the checks' thresholds, the table's source, the gripper, the workspace},
//    "images": [{"id", "best": index of the first planned grasp or null,
//                "grasps": [{"index" (rank in the refined file), "status": "planned" | "rejected",
//                            "reasons": [{"code", "message"}] (empty when planned),
//                            "rect": {x, y, theta, w, h, score},
//                            "in_base": {"center_mm", "approach", "closing_axis", "approach_tilt_deg",
//                                        "closing_axis_tilt_deg"} (absent when the refiner gave no 3-D grasp),
//                            "tool_r_choices_deg": [r, r + 180], "tool_r_deg": the chosen one or null,
//                            "gripper": {"max_opening_mm", "object_width_mm", "side_margin_mm", "command"},
//                            "fingers_above_table_mm": number or null,
//                            "waypoints": [{"name", "gripper", "x_mm", "y_mm", "z_mm", "r_deg",
//                                           "j1_deg", "j2_deg", "j3_deg", "j4_deg"}] (pre_grasp, grasp, lift)}]}],
//    "summary": {"images", "grasps", "planned", "rejected", "images_with_a_plan", "rejections": {code: count}}}
#include <cmath>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/app_util.h"
#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/grasp_to_joints.h>
#include <grasp/detect/predictions.h>

namespace grasp::app {

namespace {

using calib::GraspPlan;
using calib::GraspPoseInCamera;
using calib::PlanOptions;

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A 3-vector field of grasp3d; throws InputError naming the JSON path.
Eigen::Vector3d ReadVec3(const nlohmann::json& g, const char* key, const std::string& where) {
  const auto it = g.find(key);
  if (it == g.end() || !it->is_array() || it->size() != 3)
    throw InputError(where + "." + key + ": expected an array of 3 numbers");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!(*it)[i].is_number()) throw InputError(where + "." + key + "[" + std::to_string(i) + "]: not a number");
    v[i] = (*it)[i].get<double>();
  }
  if (!v.allFinite()) throw InputError(where + "." + key + ": not finite");
  return v;
}

double ReadNumber(const nlohmann::json& g, const char* key, const std::string& where) {
  const auto it = g.find(key);
  if (it == g.end() || !it->is_number()) throw InputError(where + "." + key + ": expected a number");
  const double v = it->get<double>();
  if (!std::isfinite(v)) throw InputError(where + "." + key + ": not finite");
  return v;
}

nlohmann::json PlanJson(const GraspPlan& p) {
  nlohmann::json wps = nlohmann::json::array();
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
  nlohmann::json j = {
      {"in_base",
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
  return j;
}

}  // namespace

Eigen::Isometry3d TableFromCamera(const calib::HandEyeCalibration& cal, double table_z_mm) {
  if (cal.setup != calib::HandEyeSetup::kEyeToHand)
    throw InputError("a scene seen from a calibrated camera needs an eye-to-hand calibration (this one is " +
                     calib::ToString(cal.setup) + ")");
  calib::Plane plane = cal.table_plane_in_base ? *cal.table_plane_in_base : calib::TableAtHeight(table_z_mm);
  if (plane.normal.z() < 0) plane = calib::Plane{-plane.normal, -plane.offset_m};
  // The table frame: z along the plane's normal, origin where the base's vertical axis meets the plane, x as close
  // to the base's x as the plane allows.
  Eigen::Isometry3d base_from_table = Eigen::Isometry3d::Identity();
  const Eigen::Vector3d z = plane.normal;
  const Eigen::Vector3d x = (Eigen::Vector3d::UnitX() - z.x() * z).normalized();
  base_from_table.linear().col(0) = x;
  base_from_table.linear().col(1) = z.cross(x);
  base_from_table.linear().col(2) = z;
  base_from_table.translation() = Eigen::Vector3d(0, 0, -plane.offset_m / z.z());
  return base_from_table.inverse() * cal.BaseFromCamera();
}

PlanOptions PlanOptionsFor(const calib::HandEyeCalibration& cal) {
  PlanOptions o;
  if (cal.arm.dobot) o.arm = *cal.arm.dobot;
  if (cal.table_plane_in_base) o.table_in_base = *cal.table_plane_in_base;
  return o;
}

nlohmann::json PlanTargets(const Predictions& refined, const calib::HandEyeCalibration& cal, const PlanOptions& opt,
                           bool require_force_closure, const std::string& where) {
  if (cal.setup != calib::HandEyeSetup::kEyeToHand)
    throw InputError("grasp plan needs an eye-to-hand calibration (the camera fixed above the table); this one is " +
                     calib::ToString(cal.setup) + ", whose camera moves with the flange");
  opt.Check();
  const Eigen::Isometry3d base_from_camera = cal.BaseFromCamera();
  nlohmann::json images = nlohmann::json::array();
  std::map<std::string, int> rejections;
  int grasps = 0, planned = 0, with_plan = 0;
  for (size_t i = 0; i < refined.images.size(); ++i) {
    const ImagePredictions& im = refined.images[i];
    nlohmann::json list = nlohmann::json::array();
    nlohmann::json best = nullptr;
    for (size_t k = 0; k < im.grasps.size(); ++k) {
      const PredictedGrasp& pg = im.grasps[k];
      const std::string at = where + ": images[" + std::to_string(i) + "].grasps[" + std::to_string(k) + "].grasp3d";
      const GraspRect& r = pg.rect;
      nlohmann::json out = {{"index", k},
                            {"rect", {{"x", r.x}, {"y", r.y}, {"theta", r.theta}, {"w", r.w}, {"h", r.h}, {"score", r.score}}}};
      std::vector<calib::Rejection> reasons;
      const auto g3 = pg.extra.find("grasp3d");
      if (g3 == pg.extra.end() || !g3->is_object()) {
        reasons.push_back({"not_refined", "no grasp3d: run grasp refine first"});
      } else {
        const nlohmann::json& g = *g3;
        if (!g.value("feasible", false))
          reasons.push_back({"refiner_infeasible", "the refiner: " + g.value("infeasible_reason", std::string("infeasible"))});
        else if (require_force_closure && !g.value("force_closure", false))
          reasons.push_back({"not_force_closure", "the refiner found no force closure for this grasp"});
        if (g.value("approximate", false))
          reasons.push_back({"approximate_geometry", "refined on nominal intrinsics (range depth without its own): its "
                                                     "metric position is not trustworthy enough to move an arm"});
        if (g.contains("center_m")) {
          GraspPoseInCamera pose;
          pose.center_m = ReadVec3(g, "center_m", at);
          pose.closing_axis = ReadVec3(g, "closing_axis", at);
          pose.approach = ReadVec3(g, "approach", at);
          pose.opening_mm = ReadNumber(g, "opening_mm", at);
          if (g.contains("grasp_height_mm")) {
            // The refiner's table: grasp_height_mm below the grasp point along the approach (its table normal).
            const double h = ReadNumber(g, "grasp_height_mm", at) / 1000;
            const Eigen::Vector3d n = -pose.approach.normalized();
            const Eigen::Vector3d on_table = pose.center_m - h * n;
            pose.table_in_camera = calib::Plane{n, -n.dot(on_table)};
          }
          GraspPlan plan;
          try {
            plan = calib::PlanGrasp(pose, base_from_camera, opt);
          } catch (const InputError& e) {
            throw InputError(at + ": " + e.what());
          }
          out.update(PlanJson(plan));
          reasons.insert(reasons.end(), plan.rejections.begin(), plan.rejections.end());
          if (!reasons.empty()) out["waypoints"] = nlohmann::json::array();
        }
      }
      nlohmann::json rj = nlohmann::json::array();
      for (const auto& x : reasons) {
        rj.push_back({{"code", x.code}, {"message", x.message}});
        ++rejections[x.code];
      }
      out["status"] = reasons.empty() ? "planned" : "rejected";
      out["reasons"] = rj;
      ++grasps;
      if (reasons.empty()) {
        ++planned;
        if (best.is_null()) best = k;
      }
      list.push_back(out);
    }
    with_plan += !best.is_null();
    images.push_back({{"id", im.id}, {"best", best}, {"grasps", list}});
  }
  nlohmann::json options = {
      {"max_approach_tilt_deg", opt.max_approach_tilt_deg},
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
  return {{"format", "grasp-targets/1"},
          {"frame", "the Dobot's base frame as the firmware reports it: x, y, z of the tool point in mm, r = J1 + J4 "
                    "and the joints in degrees, J3 in the firmware's absolute convention"},
          {"options", options},
          {"images", images},
          {"summary",
           {{"images", refined.images.size()},
            {"grasps", grasps},
            {"planned", planned},
            {"rejected", grasps - planned},
            {"images_with_a_plan", with_plan},
            {"rejections", rejections}}}};
}

std::string FormatPlanSummary(const nlohmann::json& t, size_t max_images) {
  std::ostringstream os;
  os << std::fixed << std::setprecision(1);
  const auto& s = t.at("summary");
  os << "planned " << s.at("planned").get<int>() << " of " << s.at("grasps").get<int>() << " grasps; "
     << s.at("images_with_a_plan").get<int>() << " of " << s.at("images").get<int>() << " images have one";
  if (!s.at("rejections").empty()) {
    os << "; rejections:";
    for (const auto& [code, n] : s.at("rejections").items()) os << " " << code << " " << n.get<int>();
  }
  os << "\n";
  size_t shown = 0;
  for (const auto& im : t.at("images")) {
    if (shown++ >= max_images) {
      os << "  ... (" << t.at("images").size() - max_images << " more images)\n";
      break;
    }
    os << "  " << im.at("id").get<std::string>() << ": ";
    if (im.at("best").is_null()) {
      std::string why = "no grasp";
      if (!im.at("grasps").empty() && !im.at("grasps")[0].at("reasons").empty())
        why = "first grasp: " + im.at("grasps")[0].at("reasons")[0].at("message").get<std::string>();
      os << "nothing to execute (" << why << ")\n";
      continue;
    }
    const auto& g = im.at("grasps")[im.at("best").get<size_t>()];
    const auto& w = g.at("waypoints")[1];
    os << "grasp #" << g.at("index").get<int>() << " at (" << w.at("x_mm").get<double>() << ", "
       << w.at("y_mm").get<double>() << ", " << w.at("z_mm").get<double>() << ") mm, r "
       << w.at("r_deg").get<double>() << " deg; J1..J4 " << w.at("j1_deg").get<double>() << " "
       << w.at("j2_deg").get<double>() << " " << w.at("j3_deg").get<double>() << " " << w.at("j4_deg").get<double>()
       << " deg; object " << g.at("gripper").at("object_width_mm").get<double>() << " mm of "
       << g.at("gripper").at("max_opening_mm").get<double>() << "\n";
  }
  return os.str();
}

void AddPlan(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string calibration, in, out, gripper;
    double max_approach_tilt_deg = 10, max_closing_tilt_deg = 10, pre_mm = 40, lift_mm = 40, table_clearance_mm = 1;
    double table_z_mm = NAN, tool_x = NAN, tool_y = NAN, tool_z = NAN, closing_angle_deg = 0;
    bool allow_no_force_closure = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "plan", "Map refined 3-D grasps into the Dobot Magician's base frame and write joint targets (pre-grasp, grasp, "
              "lift) for those a 4-axis arm can execute; the others with their reasons");
  sub->add_option("--calibration", o->calibration, "Eye-to-hand calibration (grasp-calibration/1)")->required();
  sub->add_option("--in", o->in, "Refined grasps (grasp refine's output, with grasp3d)")->required();
  sub->add_option("--out", o->out, "Joint targets to write (grasp-targets/1)")->required();
  sub->add_option("--gripper", o->gripper, "Gripper geometry JSON (default: the Dobot Magician gripper kit)");
  sub->add_option("--max-approach-tilt-deg", o->max_approach_tilt_deg, "Largest angle of the approach from vertical");
  sub->add_option("--max-closing-tilt-deg", o->max_closing_tilt_deg, "Largest angle of the closing axis from horizontal");
  sub->add_option("--pre-grasp-mm", o->pre_mm, "Pre-grasp height above the grasp point");
  sub->add_option("--lift-mm", o->lift_mm, "Lift height above the grasp point");
  sub->add_option("--table-clearance-mm", o->table_clearance_mm, "Fingers' lowest corner at least this above the table");
  sub->add_option("--table-z-mm", o->table_z_mm,
                  "The table as the plane z = this in the base frame (default: the calibration's table plane, else "
                  "the table each grasp was measured on)");
  sub->add_option("--tool-offset-x-mm", o->tool_x, "Tool point (between the fingertips) in the flange frame, x");
  sub->add_option("--tool-offset-y-mm", o->tool_y, "... y");
  sub->add_option("--tool-offset-z-mm", o->tool_z, "... z (positive: lower)");
  sub->add_option("--gripper-closing-angle-deg", o->closing_angle_deg,
                  "Angle of the jaws' closing axis from the tool's x axis");
  sub->add_flag("--allow-no-force-closure", o->allow_no_force_closure,
                "Also plan grasps the refiner found feasible but not in force closure");
  cmds.push_back({sub, [o]() {
                    const calib::HandEyeCalibration cal = calib::LoadCalibration(o->calibration);
                    PlanOptions opt = PlanOptionsFor(cal);
                    if (!o->gripper.empty()) opt.gripper = LoadGripper(o->gripper);
                    opt.max_approach_tilt_deg = o->max_approach_tilt_deg;
                    opt.max_closing_axis_tilt_deg = o->max_closing_tilt_deg;
                    opt.pre_grasp_height_mm = o->pre_mm;
                    opt.lift_height_mm = o->lift_mm;
                    opt.table_clearance_mm = o->table_clearance_mm;
                    opt.gripper_closing_angle_deg = o->closing_angle_deg;
                    if (!std::isnan(o->table_z_mm)) opt.table_in_base = calib::TableAtHeight(o->table_z_mm);
                    if (!std::isnan(o->tool_x)) opt.arm.tool_offset_x_mm = o->tool_x;
                    if (!std::isnan(o->tool_y)) opt.arm.tool_offset_y_mm = o->tool_y;
                    if (!std::isnan(o->tool_z)) opt.arm.tool_offset_z_mm = o->tool_z;
                    const Predictions p = LoadPredictions(o->in);
                    nlohmann::json t = PlanTargets(p, cal, opt, !o->allow_no_force_closure, o->in);
                    t["calibration"] = o->calibration;
                    t["refined"] = o->in;
                    WriteFileAtomic(o->out, t.dump(1) + "\n");
                    std::cout << FormatPlanSummary(t, 20) << "-> " << o->out << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
