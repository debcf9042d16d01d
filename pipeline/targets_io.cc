// The targets file's JSON (targets_io.h): every grasp's plan or rejection, the options and the summary written;
// all of it read back into the same Targets, every value checked (the summary recomputed).
#include <grasp/pipeline/targets_io.h>

#include <cmath>
#include <vector>

#include <nlohmann/json.hpp>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/math.h>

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

Targets LoadTargets(const std::string& path) { return TargetsFromJson(ReadJsonFile(path), path); }

namespace {

// Millimetres in the Dobot's base frame (either sign; 10 m is no Dobot's reach), angles in degrees.
const NumberRange kMm = NumberRange::Any(1e4), kDegrees = NumberRange::Closed(-360, 360);

Eigen::Vector3d Vec3In(const JsonIn& v, const NumberRange& r) {
  const std::vector<double> n = v.Numbers(3, r, "[x, y, z]");
  return {n[0], n[1], n[2]};
}

// The planner's settings beyond those execution checks with (read after those, so that a value execution refuses
// is named first).
void ReadPlannerOptions(const JsonIn& o, kinematics::PlanOptions* opt, bool* require_force_closure) {
  o.Get("max_approach_tilt_deg", &opt->max_approach_tilt_deg, {0, 90, false, true});
  o.Get("max_closing_axis_tilt_deg", &opt->max_closing_axis_tilt_deg, {0, 90, false, true});
  o.Get("pre_grasp_height_mm", &opt->pre_grasp_height_mm, NumberRange::NonNegative(1e4));
  o.Get("lift_height_mm", &opt->lift_height_mm, NumberRange::NonNegative(1e4));
  if (const auto t = o.Find("table")) {
    // The words the writer puts for none, or a plane of the base frame (metres; its up side +z), as written.
    const nlohmann::json& v = t->json();
    const bool plane = v.is_object() && v.size() == 2 && v.contains("normal") && v.contains("offset_m");
    if (!plane && !v.is_string()) t->Fail("must be \"measured with each grasp\" or {\"normal\", \"offset_m\"}");
    if (plane) {
      Plane p;
      p.normal = Vec3In((*t)["normal"], NumberRange::Any(1.000001));
      if (std::fabs(p.normal.norm() - 1) > 1e-6 || std::fabs(p.normal.z()) < 0.5)
        (*t)["normal"].Fail("must be a unit vector within 60 deg of vertical");
      p.offset_m = (*t)["offset_m"].Number(NumberRange::Any(1000));
      opt->table_in_base = p;
    } else {
      t->OneOf({"measured with each grasp"});
    }
  }
  o.Get("require_force_closure", require_force_closure);
  if (const auto g = o.Find("gripper")) opt->gripper = GripperFromJson(g->json(), g->at());
  o.Get("gripper_closing_angle_deg", &opt->gripper_closing_angle_deg, kDegrees);
}

// What a grasp's entry holds beyond what execution reads (read after it): its reasons, rectangle and, when it has
// a plan, the plan's geometry, yaw choice and gripper margins.
void ReadGraspReport(const JsonIn& g, bool planned, TargetGrasp* out) {
  if (const auto rs = g.Find("reasons"))
    for (const JsonIn& r : rs->Items()) {
      r.Object({"code", "message"});
      out->reasons.push_back({r["code"].NonEmptyString(), r["message"].String()});
    }
  // The status is what the reasons say (TargetGrasp::status): a file where they disagree is refused.
  if (planned && !out->reasons.empty()) g["reasons"].Fail("must be empty when the status is planned");
  if (!planned && out->reasons.empty()) g["status"].Fail("rejected, yet no reasons are given");
  if (const auto r = g.Find("rect")) {
    // Pixels of the original image (a rectangle may reach past its edge), radians, the detector's score.
    r->Object({"x", "y", "theta", "w", "h", "score"});
    const NumberRange pixels = NumberRange::Any(1e6);
    out->rect = {(*r)["x"].Number(pixels),
                 (*r)["y"].Number(pixels),
                 (*r)["theta"].Number(NumberRange::Any(2 * kPi)),
                 (*r)["w"].Number(NumberRange::Positive(1e6)),
                 (*r)["h"].Number(NumberRange::Positive(1e6)),
                 (*r)["score"].Number()};
  }
  if (!out->plan) return;
  kinematics::GraspPlan& p = *out->plan;
  if (const auto b = g.Find("in_base")) {
    b->Object({"center_mm", "approach", "closing_axis", "approach_tilt_deg", "closing_axis_tilt_deg"});
    const NumberRange unit = NumberRange::Any(1.000001);  // a direction's components (within rounding)
    if (const auto v = b->Find("center_mm")) p.center_in_base_mm = Vec3In(*v, kMm);
    if (const auto v = b->Find("approach")) p.approach_in_base = Vec3In(*v, unit);
    if (const auto v = b->Find("closing_axis")) p.closing_axis_in_base = Vec3In(*v, unit);
    b->Get("approach_tilt_deg", &p.approach_tilt_deg, kDegrees);
    b->Get("closing_axis_tilt_deg", &p.closing_axis_tilt_deg, kDegrees);
  }
  if (const auto c = g.Find("tool_r_choices_deg")) {
    const std::vector<double> r = c->Numbers(2, kDegrees, "[r, r + 180]");
    if (std::fabs(kinematics::WrapDeg(r[1] - r[0] - 180)) > 1e-6) c->Fail("must be [r, r + 180] (degrees)");
    p.yaw_choices_deg[0] = r[0], p.yaw_choices_deg[1] = r[1];
  }
  if (const auto r = g.Find("tool_r_deg"); r && !r->IsNull()) {
    const double v = r->Number(kDegrees);
    (void)g["tool_r_choices_deg"];  // required with a choice (else "missing")
    p.yaw_choice = v == p.yaw_choices_deg[0] ? 0 : v == p.yaw_choices_deg[1] ? 1 : -1;
    if (p.yaw_choice < 0) r->Fail("must be one of tool_r_choices_deg or null");
  }
  if (const auto m = g.Find("gripper")) {
    m->Object({"max_opening_mm", "object_width_mm", "side_margin_mm", "command"});  // the command: words
    m->Get("max_opening_mm", &p.max_opening_mm, NumberRange::NonNegative(1e4));
    m->Get("object_width_mm", &p.object_width_mm, NumberRange::NonNegative(1e4));
    m->Get("side_margin_mm", &p.side_margin_mm, kMm);  // negative when the object does not fit
  }
}

}  // namespace

Targets TargetsFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  // Every key this format documents; the frame's words are for people and are not read, the summary and each
  // image's "best" are recomputed from the grasps.
  j.Object({"format", "schema", "calibration", "refined", "frame", "options", "images", "summary"});
  CheckFormatTag(json, kTargetsFormat, where);
  Targets t;
  t.path = where.source();
  kinematics::PlanOptions& opt = t.options;
  if (const auto o = j.Find("options")) {
    o->Object({"max_approach_tilt_deg", "max_closing_axis_tilt_deg", "pre_grasp_height_mm", "lift_height_mm",
               "table_clearance_mm", "table", "require_force_closure", "gripper", "gripper_closing_angle_deg",
               "workspace", "arm"});
    if (const auto a = o->Find("arm")) opt.arm = calibrate::DobotGeometryFromJson(*a);
    if (const auto w = o->Find("workspace")) {
      w->Object({"radius_min_mm", "radius_max_mm", "z_min_mm", "z_max_mm"});
      kinematics::Workspace& ws = opt.workspace;
      ws.radius_min_mm = (*w)["radius_min_mm"].Number(NumberRange::NonNegative(1e4));
      ws.radius_max_mm = (*w)["radius_max_mm"].Number({ws.radius_min_mm, 1e4, true, false});
      ws.z_min_mm = (*w)["z_min_mm"].Number(kMm);
      ws.z_max_mm = (*w)["z_max_mm"].Number({ws.z_min_mm, 1e4, true, false});
    }
    // 0: the fingers may touch the table; below it they would press into it.
    o->Get("table_clearance_mm", &opt.table_clearance_mm, NumberRange::NonNegative(1e3));
    ReadPlannerOptions(*o, &opt, &t.require_force_closure);
  }
  for (const JsonIn& im : j["images"].Items()) {
    im.Object({"id", "best", "grasps"});
    TargetImage out;
    out.id = im["id"].String();
    const std::vector<JsonIn> grasps = im["grasps"].Items();
    for (size_t k = 0; k < grasps.size(); ++k) {
      const JsonIn& g = grasps[k];
      g.Object({"index", "status", "reasons", "rect", "in_base", "tool_r_choices_deg", "tool_r_deg", "gripper",
                "fingers_above_table_mm", "waypoints"});
      const bool planned = g["status"].OneOf({"planned", "rejected"}) == ToString(TargetStatus::kPlanned);
      TargetGrasp tg;
      tg.index = static_cast<int>(k);
      g.Get("index", &tg.index, NumberRange::NonNegative());
      // A plan is written with all of these keys (a grasp without one has none); a planned grasp needs its waypoints.
      bool has_plan = planned;
      for (const char* key :
           {"in_base", "tool_r_choices_deg", "tool_r_deg", "gripper", "fingers_above_table_mm", "waypoints"})
        has_plan = has_plan || g.Has(key);
      if (has_plan) {
        kinematics::GraspPlan& p = tg.plan.emplace();
        p.executable = planned;
        if (const auto f = g.Find("fingers_above_table_mm"); f && !f->IsNull())
          p.fingers_above_table_mm = f->Number(kMm);
        std::vector<JsonIn> wps;
        if (planned || g.Has("waypoints")) wps = g["waypoints"].Items();
        if (planned && wps.empty()) g["waypoints"].Fail("a planned grasp without waypoints");
        for (const JsonIn& x : wps) {
          x.Object({"name", "gripper", "x_mm", "y_mm", "z_mm", "r_deg", "j1_deg", "j2_deg", "j3_deg", "j4_deg"});
          kinematics::Waypoint wp;
          wp.name = x["name"].String();
          wp.gripper = x["gripper"].OneOf({"open", "close", "closed"});
          wp.pose = {x["x_mm"].Number(kMm), x["y_mm"].Number(kMm), x["z_mm"].Number(kMm), x["r_deg"].Number(kDegrees)};
          wp.joints = {x["j1_deg"].Number(kDegrees), x["j2_deg"].Number(kDegrees), x["j3_deg"].Number(kDegrees),
                       x["j4_deg"].Number(kDegrees)};
          p.waypoints.push_back(wp);
        }
      }
      ReadGraspReport(g, planned, &tg);
      if (tg.reasons.empty() && !out.best) out.best = k;
      out.grasps.push_back(tg);
    }
    t.images.push_back(out);
  }
  j.Get("calibration", &t.calibration);
  j.Get("refined", &t.refined);
  t.summary = Summarize(t.images);
  return t;
}

}  // namespace grasp::pipeline
