#include <grasp/calibrate/recording.h>

#include <cmath>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

#include <opencv2/imgcodecs.hpp>

namespace grasp::calib {

namespace {
constexpr const char* kFormat = "grasp-recording/1";

Eigen::Vector3d Vec3(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw InputError(where + ": expected [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw InputError(where + ": entry " + std::to_string(i) + " is not a number");
    v[i] = j[i].get<double>();
  }
  return v;
}

// Entry i of an array of numbers, or an InputError naming it (`where`[i]).
double Entry(const nlohmann::json& a, size_t i, const std::string& where) {
  if (!a[i].is_number()) throw InputError(where + "[" + std::to_string(i) + "] is not a number");
  const double v = a[i].get<double>();
  if (!std::isfinite(v)) throw InputError(where + "[" + std::to_string(i) + "] is not finite");
  return v;
}

double Num(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number())
    throw InputError(where + ": field \"" + key + "\" is missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(where + ": field \"" + key + "\" is not finite");
  return v;
}
}  // namespace

nlohmann::json ToJson(const Plane& p) {
  return {{"normal", {p.normal.x(), p.normal.y(), p.normal.z()}}, {"offset_m", p.offset_m}};
}

Plane PlaneFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object() || !j.contains("normal")) throw InputError(where + ": a plane needs \"normal\" and \"offset_m\"");
  Plane p;
  p.normal = Vec3(j["normal"], where + ".normal");
  const double n = p.normal.norm();
  if (!(n > 1e-12)) throw InputError(where + ": the normal has zero length");
  p.offset_m = Num(j, "offset_m", where) / n;
  p.normal /= n;
  return p;
}

std::filesystem::path Recording::Resolve(const std::string& p) const {
  const std::filesystem::path path(p);
  return path.is_absolute() ? path : folder / path;
}

nlohmann::json ToJson(const Recording& r) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["setup"] = ToString(r.setup);
  j["marker"] = ToJson(r.marker);
  j["intrinsics"] = grasp::ToJson(r.camera.intrinsics);
  j["distortion"] = r.camera.distortion;
  nlohmann::json arm = {{"kind", ToString(r.arm.kind)}};
  if (r.arm.dobot) arm["geometry"] = DobotGeometryToJson(*r.arm.dobot);
  j["arm"] = arm;
  nlohmann::json facts = nlohmann::json::object();
  if (r.facts.marker_z_in_flange_m) facts["marker_z_in_flange_m"] = *r.facts.marker_z_in_flange_m;
  if (r.facts.camera_z_in_flange_m) facts["camera_z_in_flange_m"] = *r.facts.camera_z_in_flange_m;
  if (r.facts.table_plane)
    facts["table_plane"] = {{"plane_in_camera", ToJson(r.facts.table_plane->plane_in_camera)},
                            {"z_in_base_m", r.facts.table_plane->z_in_base_m},
                            {"sigma_m", r.facts.table_plane->sigma_m}};
  if (!r.facts.touched_points.empty()) {
    nlohmann::json tp = nlohmann::json::array();
    for (const auto& t : r.facts.touched_points)
      tp.push_back({{"p_in_camera", {t.p_in_camera.x(), t.p_in_camera.y(), t.p_in_camera.z()}},
                    {"p_in_base", {t.p_in_base.x(), t.p_in_base.y(), t.p_in_base.z()}},
                    {"sigma_m", t.sigma_m}});
    facts["touched_points"] = tp;
  }
  j["facts"] = facts;
  nlohmann::json views = nlohmann::json::array();
  for (const auto& v : r.views) {
    nlohmann::json jv = {{"name", v.name}};
    if (v.dobot) jv["dobot"] = {{"x_mm", v.dobot->x_mm}, {"y_mm", v.dobot->y_mm}, {"z_mm", v.dobot->z_mm},
                                {"r_deg", v.dobot->r_deg}};
    else jv["base_from_flange"] = MatrixToJson(v.base_from_flange);
    if (v.joints) jv["joints_deg"] = {v.joints->j1_deg, v.joints->j2_deg, v.joints->j3_deg, v.joints->j4_deg};
    if (!v.image.empty()) jv["image"] = v.image;
    if (!v.depth.empty()) jv["depth"] = v.depth;
    if (v.corners) {
      nlohmann::json c = nlohmann::json::array();
      for (size_t i = 0; i < v.corners->size(); ++i)
        c.push_back({{"id", v.corners->ids[i]}, {"u", v.corners->pixels[i].x()}, {"v", v.corners->pixels[i].y()}});
      jv["corners"] = c;
    }
    views.push_back(jv);
  }
  j["views"] = views;
  if (!r.truth.is_null()) j["truth"] = r.truth;
  return j;
}

Recording RecordingFromJson(const nlohmann::json& j, const std::string& where, const std::filesystem::path& folder) {
  if (!j.is_object()) throw InputError(where + ": a recording must be a JSON object");
  CheckFormatTag(j, kFormat, where);
  Recording r;
  r.folder = folder;
  if (!j.contains("setup") || !j["setup"].is_string()) throw InputError(where + ": \"setup\" is missing");
  r.setup = HandEyeSetupFromString(j["setup"].get<std::string>(), where);
  if (!j.contains("marker")) throw InputError(where + ": \"marker\" is missing");
  r.marker = MarkerSpecFromJson(j["marker"], where + ": marker");
  if (!j.contains("intrinsics")) throw InputError(where + ": \"intrinsics\" is missing");
  r.camera.intrinsics = IntrinsicsFromJson(j["intrinsics"], where + ": intrinsics");
  if (j.contains("distortion")) {
    const auto& d = j["distortion"];
    if (!d.is_array() || d.size() != 5) throw InputError(where + ": \"distortion\" must be [k1, k2, p1, p2, k3]");
    for (int i = 0; i < 5; ++i) r.camera.distortion[i] = Entry(d, i, where + ": distortion");
  }
  if (j.contains("arm")) {
    const auto& a = j["arm"];
    if (!a.is_object() || !a.contains("kind") || !a["kind"].is_string())
      throw InputError(where + ": \"arm\" needs a \"kind\"");
    r.arm.kind = ArmKindFromString(a["kind"].get<std::string>(), where + ": arm.kind");
    if (a.contains("geometry")) r.arm.dobot = DobotGeometryFromJson(a["geometry"], where + ": arm.geometry");
    else if (r.arm.kind == ArmKind::kDobotMagician) r.arm.dobot = DobotGeometry{};
  }
  if (j.contains("facts") && j["facts"].is_object()) {
    const auto& f = j["facts"];
    const std::string w = where + ": facts";
    if (f.contains("marker_z_in_flange_m")) r.facts.marker_z_in_flange_m = Num(f, "marker_z_in_flange_m", w);
    if (f.contains("camera_z_in_flange_m")) r.facts.camera_z_in_flange_m = Num(f, "camera_z_in_flange_m", w);
    if (f.contains("table_plane")) {
      const auto& t = f["table_plane"];
      TablePlaneFact tp;
      if (!t.contains("plane_in_camera")) throw InputError(w + ".table_plane: \"plane_in_camera\" is missing");
      tp.plane_in_camera = PlaneFromJson(t["plane_in_camera"], w + ".table_plane.plane_in_camera");
      tp.z_in_base_m = Num(t, "z_in_base_m", w + ".table_plane");
      if (t.contains("sigma_m")) tp.sigma_m = Num(t, "sigma_m", w + ".table_plane");
      if (!(tp.sigma_m > 0)) throw InputError(w + ".table_plane: sigma_m must be positive");
      r.facts.table_plane = tp;
    }
    if (f.contains("touched_points")) {
      int k = 0;
      for (const auto& t : f["touched_points"]) {
        const std::string wt = w + ".touched_points[" + std::to_string(k++) + "]";
        TouchedPoint tp;
        if (!t.contains("p_in_camera") || !t.contains("p_in_base"))
          throw InputError(wt + ": needs \"p_in_camera\" and \"p_in_base\"");
        tp.p_in_camera = Vec3(t["p_in_camera"], wt + ".p_in_camera");
        tp.p_in_base = Vec3(t["p_in_base"], wt + ".p_in_base");
        if (t.contains("sigma_m")) tp.sigma_m = Num(t, "sigma_m", wt);
        if (!(tp.sigma_m > 0)) throw InputError(wt + ": sigma_m must be positive");
        r.facts.touched_points.push_back(tp);
      }
    }
  }
  if (!j.contains("views") || !j["views"].is_array()) throw InputError(where + ": \"views\" is missing");
  int k = 0;
  for (const auto& jv : j["views"]) {
    const std::string w = where + ": views[" + std::to_string(k) + "]";
    RecordingView v;
    v.name = jv.value("name", std::to_string(k));
    ++k;
    if (jv.contains("dobot")) {
      const auto& d = jv["dobot"];
      v.dobot = DobotPose{Num(d, "x_mm", w + ".dobot"), Num(d, "y_mm", w + ".dobot"), Num(d, "z_mm", w + ".dobot"),
                          Num(d, "r_deg", w + ".dobot")};
      v.base_from_flange = BaseFromFlange(*v.dobot);
    } else if (jv.contains("base_from_flange")) {
      v.base_from_flange = MatrixFromJson(jv["base_from_flange"], w + ".base_from_flange");
    } else {
      throw InputError(w + ": needs \"dobot\" (x_mm, y_mm, z_mm, r_deg) or \"base_from_flange\"");
    }
    if (jv.contains("joints_deg")) {
      const auto& q = jv["joints_deg"];
      if (!q.is_array() || q.size() != 4) throw InputError(w + ": joints_deg must be [j1, j2, j3, j4]");
      const std::string wq = w + ": joints_deg";
      v.joints = DobotJoints{Entry(q, 0, wq), Entry(q, 1, wq), Entry(q, 2, wq), Entry(q, 3, wq)};
    }
    v.image = jv.value("image", std::string());
    v.depth = jv.value("depth", std::string());
    if (jv.contains("corners")) {
      CornerObservation obs;
      int c = 0;
      for (const auto& jc : jv["corners"]) {
        const std::string wc = w + ".corners[" + std::to_string(c++) + "]";
        const int id = static_cast<int>(Num(jc, "id", wc));
        if (id < 0 || id >= r.marker.NumCorners())
          throw InputError(wc + ": id " + std::to_string(id) + " is not a corner of the marker");
        obs.ids.push_back(id);
        obs.pixels.emplace_back(Num(jc, "u", wc), Num(jc, "v", wc));
      }
      v.corners = obs;
    } else if (v.image.empty()) {
      throw InputError(w + ": needs \"corners\" or an \"image\" to detect them in");
    }
    r.views.push_back(std::move(v));
  }
  if (j.contains("truth")) r.truth = j["truth"];
  return r;
}

Recording LoadRecording(const std::filesystem::path& path) {
  return RecordingFromJson(ReadJsonFile(path), path.string(), path.parent_path());
}

void SaveRecording(const Recording& r, const std::filesystem::path& path) {
  WriteFileAtomic(path, ToJson(r).dump(1) + "\n");
}

std::vector<std::string> DetectCorners(Recording* r) {
  std::vector<std::string> failed;
  for (auto& v : r->views) {
    if (v.corners) continue;
    const std::filesystem::path p = r->Resolve(v.image);
    const cv::Mat img = cv::imread(p.string(), cv::IMREAD_GRAYSCALE);
    if (img.empty()) throw InputError(p.string() + ": cannot read the image of view " + v.name);
    v.corners = DetectMarker(img, r->marker, r->camera);
    if (v.corners->size() < 4) failed.push_back(v.name);
  }
  return failed;
}

}  // namespace grasp::calib
