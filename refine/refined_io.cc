#include <grasp/refine/refined_io.h>

#include <cmath>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::refine {

namespace {

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

Eigen::Vector3d ReadVec3(const JsonIn& j, const NumberRange& r) {
  const std::vector<double> v = j.Numbers(3, r, "[x, y, z]");
  return {v[0], v[1], v[2]};
}

// A direction: written as a unit vector (a few digits of slack).
Eigen::Vector3d ReadDirection(const JsonIn& j) {
  const Eigen::Vector3d v = ReadVec3(j, NumberRange::Any(1.01));
  if (std::abs(v.norm() - 1) > 1e-3) j.Fail("must be a unit vector, has length " + std::to_string(v.norm()));
  return v;
}

}  // namespace

Grasp3DRecord RecordOf(const RefinedGrasp& g, bool approximate) {
  Grasp3DRecord r;
  r.feasible = g.report.feasible;
  r.force_closure = g.quality.force_closure;
  r.approximate = approximate;
  r.infeasible_reason = g.report.infeasible_reason;
  r.pose = g.grasp3d;
  r.quality = g.quality;
  return r;
}

Grasp3DRecord UnusableDepthRecord(const std::string& why) {
  Grasp3DRecord r;
  r.infeasible_reason = "depth unusable: " + why;
  return r;
}

nlohmann::json ToJson(const Grasp3DRecord& r) {
  if (!r.pose)
    return {{"feasible", r.feasible}, {"force_closure", r.force_closure}, {"infeasible_reason", r.infeasible_reason}};
  const Grasp3D& g = *r.pose;
  const GraspQuality q = r.quality.value_or(GraspQuality{});
  nlohmann::json j = {
      {"center_m", Vec3(g.center_m)},
      {"contacts_m", {Vec3(g.contact1_m), Vec3(g.contact2_m)}},
      {"closing_axis", Vec3(g.closing_axis)},
      {"approach", Vec3(g.approach)},
      {"opening_mm", g.opening_mm},
      {"approach_depth_mm", g.approach_depth_mm},
      {"grasp_height_mm", g.grasp_height_mm},
      {"quality",
       {{"antipodal_angle_deg", q.antipodal_angle_deg},
        {"edge_distance_mm", q.edge_distance_mm},
        {"clearance_mm", q.clearance_mm}}},
      {"force_closure", r.force_closure},
      {"feasible", r.feasible},
      {"approximate", r.approximate}};
  if (!r.feasible) j["infeasible_reason"] = r.infeasible_reason;
  return j;
}

Grasp3DRecord Grasp3DFromJson(const JsonIn& j) {
  j.Object({"center_m", "contacts_m", "closing_axis", "approach", "opening_mm", "approach_depth_mm",
            "grasp_height_mm", "quality", "force_closure", "feasible", "approximate", "infeasible_reason"});
  Grasp3DRecord r;
  j.Get("feasible", &r.feasible);
  j.Get("force_closure", &r.force_closure);
  j.Get("approximate", &r.approximate);
  j.Get("infeasible_reason", &r.infeasible_reason);
  // Camera frame, metres: nothing a camera sees over a table is 100 m away.
  const NumberRange metres = NumberRange::Any(100);
  if (j.Has("center_m")) {
    Grasp3D g;
    g.center_m = ReadVec3(j["center_m"], metres);
    if (!(g.center_m.z() > 0)) j["center_m"][2].Fail("must be positive (the grasp is in front of the camera)");
    g.closing_axis = ReadDirection(j["closing_axis"]);
    g.approach = ReadDirection(j["approach"]);
    g.opening_mm = j["opening_mm"].Number(NumberRange::Positive(1000));
    // Heights above the table and below the object's top: either sign where the refiner found no object under
    // the jaws (the height map's noise about the table).
    g.grasp_height_mm = std::nan("");
    j.Get("grasp_height_mm", &g.grasp_height_mm, NumberRange::Any(1000));
    g.approach_depth_mm = 0;
    j.Get("approach_depth_mm", &g.approach_depth_mm, NumberRange::Any(1000));
    g.contact1_m = g.contact2_m = g.center_m;
    if (const auto c = j.Find("contacts_m")) {
      c->Array(2, "[[x, y, z], [x, y, z]]");
      g.contact1_m = ReadVec3((*c)[0], metres);
      g.contact2_m = ReadVec3((*c)[1], metres);
    }
    r.pose = g;
  } else {
    // Without a pose the record says why (an image whose depth was unusable): nothing else may be there.
    for (const char* key : {"contacts_m", "closing_axis", "approach", "opening_mm", "approach_depth_mm",
                            "grasp_height_mm", "quality"})
      if (j.Has(key)) j["center_m"].Fail(std::string("missing (the record has \"") + key + "\")");
    if (r.feasible) j["center_m"].Fail("missing (a feasible grasp has a pose)");
  }
  if (const auto q = j.Find("quality")) {
    q->Object({"antipodal_angle_deg", "edge_distance_mm", "clearance_mm"});
    GraspQuality quality;
    q->Get("antipodal_angle_deg", &quality.antipodal_angle_deg, NumberRange::Closed(0, 180));
    q->Get("edge_distance_mm", &quality.edge_distance_mm, NumberRange::NonNegative(1e4));
    q->Get("clearance_mm", &quality.clearance_mm, NumberRange::Any(1e4));  // negative: a collision
    quality.force_closure = r.force_closure;
    r.quality = quality;
  }
  return r;
}

Grasp3DRecord Grasp3DFromJson(const nlohmann::json& j, const JsonPlace& where) {
  return Grasp3DFromJson(JsonIn(j, where));
}

std::optional<Grasp3DRecord> ReadGrasp3D(const PredictedGrasp& g, const JsonPlace& grasp) {
  const auto it = g.extra.find("grasp3d");
  if (it == g.extra.end()) return std::nullopt;
  return Grasp3DFromJson(JsonIn(*it, grasp.Key("grasp3d")));
}

nlohmann::json ToJson(const RefineReport& r) {
  nlohmann::json shares = nlohmann::json::object();
  for (const auto& s : r.shares) shares[s.name] = s.cost;
  return {{"refined", r.refined},         {"converged", r.converged},   {"cost_initial", r.cost_initial},
          {"cost_global", r.cost_global}, {"cost_final", r.cost_final}, {"iterations", r.iterations},
          {"global_evaluations", r.global_evaluations}, {"restarts", r.restarts},
          {"centred_along_face", r.centred_along_face},
          {"dominant", r.dominant},       {"costs", shares},            {"ms", r.seconds * 1000}};
}

void StoreRefinement(const RefinedGrasp& r, bool approximate, PredictedGrasp* g) {
  const GraspRect in = g->rect;
  g->extra["input"] = {{"x", in.x}, {"y", in.y}, {"theta", in.theta}, {"w", in.w}, {"h", in.h}};
  g->extra["grasp3d"] = ToJson(RecordOf(r, approximate));
  g->extra["refine_report"] = ToJson(r.report);
  g->rect = r.rect;
  g->rect.score = in.score;
}

}  // namespace grasp::refine
