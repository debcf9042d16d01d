#include <grasp/core/math.h>
#include <grasp/calibrate/calibration_io.h>

#include <cmath>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::calib {

namespace {
constexpr const char* kFormat = "grasp-calibration/1";

double Num(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number())
    throw InputError(where + ": field \"" + key + "\" is missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw InputError(where + ": field \"" + key + "\" is not finite");
  return v;
}

double NumOr(const nlohmann::json& j, const char* key, double fallback, const std::string& where) {
  return j.contains(key) ? Num(j, key, where) : fallback;
}
}  // namespace

void CheckFormatTag(const nlohmann::json& j, const std::string& expected, const std::string& where, bool required) {
  const char* key = j.contains("format") ? "format" : j.contains("schema") ? "schema" : nullptr;
  if (!key) {
    if (required) throw InputError(where + ": \"format\" must be \"" + expected + "\"");
    return;
  }
  if (!j[key].is_string() || j[key].get<std::string>() != expected)
    throw InputError(where + ": \"" + key + "\" must be \"" + expected + "\"");
}

std::string ToString(ArmKind k) { return k == ArmKind::kDobotMagician ? "dobot_magician" : "generic_6dof"; }

ArmKind ArmKindFromString(const std::string& s, const std::string& where) {
  if (s == "dobot_magician") return ArmKind::kDobotMagician;
  if (s == "generic_6dof") return ArmKind::kGeneric6Dof;
  throw InputError(where + ": arm kind must be \"dobot_magician\" or \"generic_6dof\", got \"" + s + "\"");
}

std::string ToString(HandEyeSetup s) { return s == HandEyeSetup::kEyeToHand ? "eye_to_hand" : "eye_in_hand"; }

HandEyeSetup HandEyeSetupFromString(const std::string& s, const std::string& where) {
  if (s == "eye_to_hand") return HandEyeSetup::kEyeToHand;
  if (s == "eye_in_hand") return HandEyeSetup::kEyeInHand;
  throw InputError(where + ": setup must be \"eye_to_hand\" or \"eye_in_hand\", not \"" + s + "\"");
}

Eigen::Isometry3d HandEyeCalibration::BaseFromCamera(const Eigen::Isometry3d& base_from_flange) const {
  if (setup == HandEyeSetup::kEyeToHand) return base_from_camera;
  return base_from_flange * flange_from_camera;
}

Eigen::Isometry3d BaseFromFlange(const DobotPose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(p.r_deg * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(p.x_mm, p.y_mm, p.z_mm) * 1e-3;
  return t;
}

nlohmann::json MatrixToJson(const Eigen::Isometry3d& t) {
  nlohmann::json rows = nlohmann::json::array();
  const Eigen::Matrix4d m = t.matrix();
  for (int r = 0; r < 4; ++r) rows.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return rows;
}

Eigen::Isometry3d MatrixFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 4) throw InputError(where + ": expected a 4x4 matrix (4 rows)");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    if (!j[r].is_array() || j[r].size() != 4) throw InputError(where + ": row " + std::to_string(r) + " needs 4 numbers");
    for (int c = 0; c < 4; ++c) {
      if (!j[r][c].is_number()) throw InputError(where + ": entry (" + std::to_string(r) + "," + std::to_string(c) + ") is not a number");
      m(r, c) = j[r][c].get<double>();
      if (!std::isfinite(m(r, c))) throw InputError(where + ": entry (" + std::to_string(r) + "," + std::to_string(c) + ") is not finite");
    }
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-5 || rot.determinant() < 0)
    throw InputError(where + ": the upper-left 3x3 block is not a rotation");
  if (std::abs(m(3, 0)) + std::abs(m(3, 1)) + std::abs(m(3, 2)) > 1e-9 || std::abs(m(3, 3) - 1) > 1e-9)
    throw InputError(where + ": the last row must be 0 0 0 1");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // Re-orthonormalise (a file holds a few digits); the nearest rotation through the quaternion.
  t.linear() = Eigen::Quaterniond(rot).normalized().toRotationMatrix();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

nlohmann::json DobotGeometryToJson(const DobotGeometry& g) {
  const auto& l = g.limits;
  return {{"rear_arm_mm", g.rear_arm_mm},
          {"forearm_mm", g.forearm_mm},
          {"end_offset_x_mm", g.end_offset_x_mm},
          {"end_offset_z_mm", g.end_offset_z_mm},
          {"j2_axis_height_mm", g.j2_axis_height_mm},
          {"tool_offset_x_mm", g.tool_offset_x_mm},
          {"tool_offset_y_mm", g.tool_offset_y_mm},
          {"tool_offset_z_mm", g.tool_offset_z_mm},
          {"limits_deg",
           {{"j1", {l.j1_min, l.j1_max}},
            {"j2", {l.j2_min, l.j2_max}},
            {"j3", {l.j3_min, l.j3_max}},
            {"j4", {l.j4_min, l.j4_max}},
            {"j3_convention", l.j3_convention == J3Convention::kAbsolute ? "absolute" : "relative"}}}};
}

DobotGeometry DobotGeometryFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": the arm geometry must be an object");
  DobotGeometry g;
  g.rear_arm_mm = NumOr(j, "rear_arm_mm", g.rear_arm_mm, where);
  g.forearm_mm = NumOr(j, "forearm_mm", g.forearm_mm, where);
  g.end_offset_x_mm = NumOr(j, "end_offset_x_mm", g.end_offset_x_mm, where);
  g.end_offset_z_mm = NumOr(j, "end_offset_z_mm", g.end_offset_z_mm, where);
  g.j2_axis_height_mm = NumOr(j, "j2_axis_height_mm", g.j2_axis_height_mm, where);
  g.tool_offset_x_mm = NumOr(j, "tool_offset_x_mm", g.tool_offset_x_mm, where);
  g.tool_offset_y_mm = NumOr(j, "tool_offset_y_mm", g.tool_offset_y_mm, where);
  g.tool_offset_z_mm = NumOr(j, "tool_offset_z_mm", g.tool_offset_z_mm, where);
  if (j.contains("limits_deg")) {
    const auto& l = j["limits_deg"];
    const std::string w = where + ".limits_deg";
    auto pair = [&](const char* key, double* lo, double* hi) {
      if (!l.contains(key)) return;
      if (!l[key].is_array() || l[key].size() != 2 || !l[key][0].is_number() || !l[key][1].is_number())
        throw InputError(w + ": \"" + key + "\" must be [min, max] in degrees");
      *lo = l[key][0].get<double>();
      *hi = l[key][1].get<double>();
    };
    pair("j1", &g.limits.j1_min, &g.limits.j1_max);
    pair("j2", &g.limits.j2_min, &g.limits.j2_max);
    pair("j3", &g.limits.j3_min, &g.limits.j3_max);
    pair("j4", &g.limits.j4_min, &g.limits.j4_max);
    if (l.contains("j3_convention")) {
      const std::string c = l["j3_convention"].is_string() ? l["j3_convention"].get<std::string>() : "";
      if (c == "absolute") g.limits.j3_convention = J3Convention::kAbsolute;
      else if (c == "relative") g.limits.j3_convention = J3Convention::kRelative;
      else throw InputError(w + ": j3_convention must be \"absolute\" or \"relative\"");
    }
  }
  try {
    g.Check();
  } catch (const InputError& e) {
    throw InputError(where + ": " + e.what());
  }
  return g;
}

nlohmann::json ToJson(const HandEyeCalibration& c) {
  nlohmann::json j;
  j["format"] = kFormat;
  j["setup"] = ToString(c.setup);
  if (c.setup == HandEyeSetup::kEyeToHand) {
    j["base_from_camera"] = MatrixToJson(c.base_from_camera);
    j["flange_from_marker"] = MatrixToJson(c.flange_from_marker);
  } else {
    j["flange_from_camera"] = MatrixToJson(c.flange_from_camera);
    j["base_from_marker"] = MatrixToJson(c.base_from_marker);
  }
  j["intrinsics"] = grasp::ToJson(c.intrinsics);
  j["distortion"] = c.distortion;
  if (c.table_plane_in_base)
    j["table_plane_in_base"] = {{"normal", {c.table_plane_in_base->normal.x(), c.table_plane_in_base->normal.y(),
                                            c.table_plane_in_base->normal.z()}},
                                {"offset_m", c.table_plane_in_base->offset_m}};
  j["stddev"] = c.stddev;
  j["rms_px"] = c.rms_px;
  if (c.rms_mm) j["rms_mm"] = *c.rms_mm;
  if (c.loo) {
    nlohmann::json per = nlohmann::json::array();
    for (const auto& v : c.loo->per_view) per.push_back({{"view", v.view}, {"rms_px", v.rms_px}, {"rms_mm", v.rms_mm}});
    j["loo"] = {{"rms_px", c.loo->rms_px}, {"rms_mm", c.loo->rms_mm}, {"per_view", per}};
  }
  j["observability"] = {{"observable", c.observability.observable},
                        {"fixed", c.observability.fixed},
                        {"unobservable", c.observability.unobservable},
                        {"eigenvalues", c.observability.eigenvalues},
                        {"condition", c.observability.condition}};
  nlohmann::json arm = {{"kind", ToString(c.arm.kind)}};
  if (c.arm.dobot) arm["geometry"] = DobotGeometryToJson(*c.arm.dobot);
  j["arm"] = arm;
  j["solver"] = c.solver;
  return j;
}

HandEyeCalibration CalibrationFromJson(const nlohmann::json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": a calibration must be a JSON object");
  CheckFormatTag(j, kFormat, where);
  HandEyeCalibration c;
  if (!j.contains("setup") || !j["setup"].is_string()) throw InputError(where + ": \"setup\" is missing");
  c.setup = HandEyeSetupFromString(j["setup"].get<std::string>(), where);
  auto mat = [&](const char* key) {
    if (!j.contains(key)) throw InputError(where + ": \"" + key + "\" is missing (setup " + ToString(c.setup) + ")");
    return MatrixFromJson(j[key], where + ": " + key);
  };
  if (c.setup == HandEyeSetup::kEyeToHand) {
    c.base_from_camera = mat("base_from_camera");
    c.flange_from_marker = mat("flange_from_marker");
  } else {
    c.flange_from_camera = mat("flange_from_camera");
    c.base_from_marker = mat("base_from_marker");
  }
  if (!j.contains("intrinsics")) throw InputError(where + ": \"intrinsics\" is missing");
  c.intrinsics = IntrinsicsFromJson(j["intrinsics"], where + ": intrinsics");
  if (j.contains("distortion")) {
    const auto& d = j["distortion"];
    if (!d.is_array() || d.size() != 5) throw InputError(where + ": \"distortion\" must be [k1, k2, p1, p2, k3]");
    for (int i = 0; i < 5; ++i) {
      if (!d[i].is_number()) throw InputError(where + ": distortion[" + std::to_string(i) + "] is not a number");
      c.distortion[i] = d[i].get<double>();
    }
  }
  if (j.contains("table_plane_in_base") && !j["table_plane_in_base"].is_null()) {
    const auto& p = j["table_plane_in_base"];
    const std::string w = where + ": table_plane_in_base";
    if (!p.is_object() || !p.contains("normal") || !p["normal"].is_array() || p["normal"].size() != 3)
      throw InputError(w + " needs \"normal\": [nx, ny, nz] and \"offset_m\"");
    Plane plane;
    for (int i = 0; i < 3; ++i) {
      if (!p["normal"][i].is_number()) throw InputError(w + ": normal[" + std::to_string(i) + "] is not a number");
      plane.normal[i] = p["normal"][i].get<double>();
    }
    const double n = plane.normal.norm();
    if (!(n > 1e-9) || !std::isfinite(n)) throw InputError(w + ": the normal has zero length");
    plane.offset_m = Num(p, "offset_m", w) / n;
    plane.normal /= n;
    c.table_plane_in_base = plane;
  }
  if (j.contains("stddev")) {
    if (!j["stddev"].is_object()) throw InputError(where + ": \"stddev\" must be an object");
    for (auto it = j["stddev"].begin(); it != j["stddev"].end(); ++it) {
      if (!it.value().is_number()) throw InputError(where + ": stddev \"" + it.key() + "\" is not a number");
      c.stddev[it.key()] = it.value().get<double>();
    }
  }
  c.rms_px = NumOr(j, "rms_px", 0, where);
  if (j.contains("rms_mm")) c.rms_mm = Num(j, "rms_mm", where);
  if (j.contains("loo") && !j["loo"].is_null()) {
    const auto& l = j["loo"];
    LeaveOneOut loo;
    loo.rms_px = Num(l, "rms_px", where + ": loo");
    loo.rms_mm = Num(l, "rms_mm", where + ": loo");
    if (l.contains("per_view"))
      for (const auto& v : l["per_view"])
        loo.per_view.push_back({v.value("view", std::string()), Num(v, "rms_px", where + ": loo.per_view"),
                                Num(v, "rms_mm", where + ": loo.per_view")});
    c.loo = loo;
  }
  if (j.contains("observability")) {
    const auto& o = j["observability"];
    c.observability.observable = o.value("observable", true);
    c.observability.fixed = o.value("fixed", std::vector<std::string>{});
    c.observability.unobservable = o.value("unobservable", std::vector<std::string>{});
    c.observability.eigenvalues = o.value("eigenvalues", std::vector<double>{});
    c.observability.condition = o.value("condition", 0.0);
    if (!c.observability.observable) {
      std::string words;
      for (const auto& s : c.observability.unobservable) words += (words.empty() ? "" : "; ") + s;
      throw InputError(where + ": the calibration is not observable (" + words + "); it cannot be used");
    }
  }
  if (j.contains("arm")) {
    const auto& a = j["arm"];
    if (!a.is_object() || !a.contains("kind") || !a["kind"].is_string())
      throw InputError(where + ": \"arm\" needs a \"kind\"");
    c.arm.kind = ArmKindFromString(a["kind"].get<std::string>(), where + ": arm.kind");
    if (a.contains("geometry")) c.arm.dobot = DobotGeometryFromJson(a["geometry"], where + ": arm.geometry");
    else if (c.arm.kind == ArmKind::kDobotMagician) c.arm.dobot = DobotGeometry{};
  }
  if (j.contains("solver")) c.solver = j["solver"];
  return c;
}

HandEyeCalibration LoadCalibration(const std::filesystem::path& path) {
  return CalibrationFromJson(ReadJsonFile(path), path.string());
}

void SaveCalibration(const HandEyeCalibration& c, const std::filesystem::path& path) {
  WriteFileAtomic(path, ToJson(c).dump(2) + "\n");
}

}  // namespace grasp::calib
