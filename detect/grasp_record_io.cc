#include <grasp/detect/grasp_record_io.h>

#include <cmath>

#include <grasp/core/io_util.h>

namespace grasp {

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

nlohmann::json ToJson(const Grasp3DRecord& r) {
  if (!r.pose)
    return {{"feasible", r.feasible}, {"force_closure", r.force_closure}, {"infeasible_reason", r.infeasible_reason}};
  const Grasp3D& g = *r.pose;
  const GraspQuality q = r.quality.value_or(GraspQuality{});
  nlohmann::json j = {{"center_m", Vec3(g.center_m)},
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
  j.Object({"center_m", "contacts_m", "closing_axis", "approach", "opening_mm", "approach_depth_mm", "grasp_height_mm",
            "quality", "force_closure", "feasible", "approximate", "infeasible_reason"});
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
    for (const char* key :
         {"contacts_m", "closing_axis", "approach", "opening_mm", "approach_depth_mm", "grasp_height_mm", "quality"})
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

nlohmann::json ToJson(const RefineReport& r) {
  nlohmann::json shares = nlohmann::json::object();
  for (const auto& s : r.shares) shares[s.name] = s.cost;
  return {{"refined", r.refined},
          {"converged", r.converged},
          {"cost_initial", r.cost_initial},
          {"cost_global", r.cost_global},
          {"cost_final", r.cost_final},
          {"iterations", r.iterations},
          {"global_evaluations", r.global_evaluations},
          {"restarts", r.restarts},
          {"centred_along_face", r.centred_along_face},
          {"grasp_set", r.grasp_set},
          {"dominant", r.dominant},
          {"costs", shares},
          {"ms", r.seconds * 1000}};
}

RefineReport RefineReportFromJson(const JsonIn& j) {
  j.Object({"refined", "converged", "cost_initial", "cost_global", "cost_final", "iterations", "global_evaluations",
            "restarts", "centred_along_face", "grasp_set", "dominant", "costs", "ms"});
  RefineReport r;
  j.Get("refined", &r.refined);
  j.Get("converged", &r.converged);
  j.Get("cost_initial", &r.cost_initial, NumberRange::NonNegative());
  j.Get("cost_global", &r.cost_global, NumberRange::NonNegative());
  j.Get("cost_final", &r.cost_final, NumberRange::NonNegative());
  j.Get("iterations", &r.iterations, NumberRange::NonNegative());
  j.Get("global_evaluations", &r.global_evaluations, NumberRange::NonNegative());
  j.Get("restarts", &r.restarts, NumberRange::NonNegative());
  j.Get("centred_along_face", &r.centred_along_face);
  j.Get("grasp_set", &r.grasp_set);
  j.Get("dominant", &r.dominant);
  if (const auto c = j.Find("costs"))
    for (const auto& [name, cost] : c->Members()) r.shares.push_back({name, cost.Number()});
  double ms = 0;
  j.Get("ms", &ms, NumberRange::NonNegative());
  r.seconds = ms / 1000;
  return r;
}

}  // namespace grasp
