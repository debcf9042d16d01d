// The recording file grasp-recording/1 (recording_io.h): written with the keys each view has, read with every key
// and value checked.
#include <grasp/calibrate/recording_io.h>

#include <nlohmann/json.hpp>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/markers_io.h>
#include <grasp/core/camera_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::calibrate {
using namespace kinematics;

namespace {
constexpr const char* kFormat = "grasp-recording/1";

Eigen::Vector3d Vec3(const JsonIn& j, const NumberRange& r) {
  const std::vector<double> v = j.Numbers(3, r, "[x, y, z]");
  return {v[0], v[1], v[2]};
}
}  // namespace

nlohmann::json ToJson(const Plane& p) {
  return {{"normal", {p.normal.x(), p.normal.y(), p.normal.z()}}, {"offset_m", p.offset_m}};
}

nlohmann::json ToJson(const Recording& r) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["setup"] = ToString(r.setup);
  j["marker"] = ToJson(r.marker);
  j["intrinsics"] = grasp::ToJson(r.camera.intrinsics);
  j["distortion"] = r.camera.DistortionOrZero();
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
    if (v.dobot)
      jv["dobot"] = {
          {"x_mm", v.dobot->x_mm}, {"y_mm", v.dobot->y_mm}, {"z_mm", v.dobot->z_mm}, {"r_deg", v.dobot->r_deg}};
    else
      jv["base_from_flange"] = MatrixToJson(v.base_from_flange);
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

Recording RecordingFromJson(const nlohmann::json& json, const JsonPlace& where, const std::filesystem::path& folder) {
  const JsonIn j(json, where);
  j.Object({"format", "schema", "setup", "marker", "intrinsics", "distortion", "arm", "facts", "views", "truth"});
  CheckFormatTag(json, kFormat, where);
  Recording r;
  r.folder = folder;
  r.setup = j["setup"].OneOf({"eye_to_hand", "eye_in_hand"}) == "eye_to_hand" ? HandEyeSetup::kEyeToHand
                                                                              : HandEyeSetup::kEyeInHand;
  r.marker = MarkerSpecFromJson(j["marker"]);
  r.camera.intrinsics = IntrinsicsFromJson(j["intrinsics"]);
  if (const auto d = j.Find("distortion")) r.camera.distortion = DistortionFromJson(*d);
  if (const auto a = j.Find("arm")) r.arm = ArmFromJson(*a);
  // Facts in metres, of either sign (heights in a frame); their sigmas positive.
  const NumberRange metres = NumberRange::Any(100), sigma = NumberRange::Positive(1);
  if (const auto f = j.Find("facts")) {
    f->Object({"marker_z_in_flange_m", "camera_z_in_flange_m", "table_plane", "touched_points"});
    if (const auto v = f->Find("marker_z_in_flange_m")) r.facts.marker_z_in_flange_m = v->Number(metres);
    if (const auto v = f->Find("camera_z_in_flange_m")) r.facts.camera_z_in_flange_m = v->Number(metres);
    if (const auto t = f->Find("table_plane")) {
      t->Object({"plane_in_camera", "z_in_base_m", "sigma_m"});
      TablePlaneFact tp;
      tp.plane_in_camera = PlaneFromJson((*t)["plane_in_camera"]);
      tp.z_in_base_m = (*t)["z_in_base_m"].Number(metres);
      t->Get("sigma_m", &tp.sigma_m, sigma);
      r.facts.table_plane = tp;
    }
    if (const auto tps = f->Find("touched_points"))
      for (const JsonIn& t : tps->Items()) {
        t.Object({"p_in_camera", "p_in_base", "sigma_m"});
        TouchedPoint tp;
        tp.p_in_camera = Vec3(t["p_in_camera"], metres);
        tp.p_in_base = Vec3(t["p_in_base"], metres);
        t.Get("sigma_m", &tp.sigma_m, sigma);
        r.facts.touched_points.push_back(tp);
      }
  }
  const Intrinsics& K = r.camera.intrinsics;
  const std::vector<JsonIn> views = j["views"].Items();
  for (size_t k = 0; k < views.size(); ++k) {
    const JsonIn& jv = views[k];
    jv.Object({"name", "dobot", "joints_deg", "base_from_flange", "image", "depth", "corners"});
    RecordingView v;
    v.name = std::to_string(k);
    jv.Get("name", &v.name);
    // Firmware positions in millimetres (either sign; 10 m is no Dobot's reach) and angles in degrees.
    const NumberRange mm = NumberRange::Any(1e4), degrees = NumberRange::Closed(-360, 360);
    if (const auto d = jv.Find("dobot")) {
      d->Object({"x_mm", "y_mm", "z_mm", "r_deg"});
      v.dobot = DobotPose{(*d)["x_mm"].Number(mm), (*d)["y_mm"].Number(mm), (*d)["z_mm"].Number(mm),
                          (*d)["r_deg"].Number(degrees)};
      v.base_from_flange = BaseFromFlange(*v.dobot);
    } else if (const auto m = jv.Find("base_from_flange")) {
      v.base_from_flange = MatrixFromJson(*m);
    } else {
      jv.Fail("needs \"dobot\" (x_mm, y_mm, z_mm, r_deg) or \"base_from_flange\"");
    }
    if (const auto q = jv.Find("joints_deg")) {
      const std::vector<double> a = q->Numbers(4, degrees, "[j1, j2, j3, j4]");
      v.joints = DobotJoints{a[0], a[1], a[2], a[3]};
    }
    jv.Get("image", &v.image);
    jv.Get("depth", &v.depth);
    if (const auto cs = jv.Find("corners")) {
      CornerObservation obs;
      for (const JsonIn& jc : cs->Items()) {
        jc.Object({"id", "u", "v"});
        obs.ids.push_back(jc["id"].Int(NumberRange::Closed(0, r.marker.NumCorners() - 1)));
        // Pixels of the image (a corner on its border included).
        obs.pixels.emplace_back(jc["u"].Number(NumberRange::Closed(0, K.width)),
                                jc["v"].Number(NumberRange::Closed(0, K.height)));
      }
      v.corners = obs;
    } else if (v.image.empty()) {
      jv.Fail("needs \"corners\" or an \"image\" to detect them in");
    }
    r.views.push_back(std::move(v));
  }
  if (const auto t = j.Find("truth")) r.truth = t->json();  // synthetic recordings: free-form, not read here
  return r;
}

Recording LoadRecording(const std::filesystem::path& path) {
  return RecordingFromJson(ReadJsonFile(path), path.string(), path.parent_path());
}

void SaveRecording(const Recording& r, const std::filesystem::path& path) {
  WriteFileAtomic(path, ToJson(r).dump(1) + "\n");
}

}  // namespace grasp::calibrate
