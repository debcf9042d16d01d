#include <grasp/refine/refined_io.h>

#include <cmath>

#include <grasp/core/io_util.h>

namespace grasp::refine {

namespace {

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// A 3-vector field; throws InputError naming the JSON path.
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

Grasp3DRecord Grasp3DFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": expected an object");
  Grasp3DRecord r;
  r.feasible = j.value("feasible", false);
  r.force_closure = j.value("force_closure", false);
  r.approximate = j.value("approximate", false);
  r.infeasible_reason = j.value("infeasible_reason", std::string());
  if (j.contains("center_m")) {
    Grasp3D g;
    g.center_m = ReadVec3(j, "center_m", where);
    g.closing_axis = ReadVec3(j, "closing_axis", where);
    g.approach = ReadVec3(j, "approach", where);
    g.opening_mm = ReadNumber(j, "opening_mm", where);
    g.grasp_height_mm = j.contains("grasp_height_mm") ? ReadNumber(j, "grasp_height_mm", where) : std::nan("");
    g.approach_depth_mm = j.value("approach_depth_mm", 0.0);
    g.contact1_m = g.contact2_m = g.center_m;
    const auto c = j.find("contacts_m");
    if (c != j.end() && c->is_array() && c->size() == 2) {
      const nlohmann::json pair = {{"a", (*c)[0]}, {"b", (*c)[1]}};
      g.contact1_m = ReadVec3(pair, "a", where + ".contacts_m[0]");
      g.contact2_m = ReadVec3(pair, "b", where + ".contacts_m[1]");
    }
    r.pose = g;
  }
  const auto q = j.find("quality");
  if (q != j.end() && q->is_object()) {
    GraspQuality quality;
    quality.antipodal_angle_deg = q->value("antipodal_angle_deg", 0.0);
    quality.edge_distance_mm = q->value("edge_distance_mm", 0.0);
    quality.clearance_mm = q->value("clearance_mm", 0.0);
    quality.force_closure = r.force_closure;
    r.quality = quality;
  }
  return r;
}

std::optional<Grasp3DRecord> ReadGrasp3D(const PredictedGrasp& g, const std::string& where) {
  const auto it = g.extra.find("grasp3d");
  if (it == g.extra.end() || !it->is_object()) return std::nullopt;
  return Grasp3DFromJson(*it, where);
}

nlohmann::json ToJson(const RefineReport& r) {
  nlohmann::json shares = nlohmann::json::object();
  for (const auto& s : r.shares) shares[s.name] = s.cost;
  return {{"refined", r.refined},         {"converged", r.converged},   {"cost_initial", r.cost_initial},
          {"cost_global", r.cost_global}, {"cost_final", r.cost_final}, {"iterations", r.iterations},
          {"global_evaluations", r.global_evaluations},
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
