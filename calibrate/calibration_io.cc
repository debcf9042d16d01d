#include <grasp/core/math.h>
#include <grasp/calibrate/calibration_io.h>

#include <cmath>
#include <cstdio>

#include <grasp/core/camera_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/core/text.h>

namespace grasp::calibrate {
using namespace kinematics;

namespace {
constexpr const char* kFormat = "grasp-calibration/1";

// Millimetres of the arm's geometry: 10 m is no Dobot's.
const NumberRange kArmMm = NumberRange::Any(1e4);

}  // namespace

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

Eigen::Isometry3d MatrixFromJson(const JsonIn& j) {
  j.Array(4, "a 4x4 matrix (4 rows of 4 numbers)");
  Eigen::Matrix4d m;
  // Rotation entries lie in [-1, 1]; translations in metres, and no camera is a kilometre from its arm.
  for (int r = 0; r < 4; ++r) {
    const std::vector<double> row = j[r].Numbers(4, NumberRange::Any(1000), "a row of 4 numbers");
    for (int c = 0; c < 4; ++c) m(r, c) = row[c];
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-5 || rot.determinant() < 0)
    j.Fail("the upper-left 3x3 block is not a rotation");
  if (std::abs(m(3, 0)) + std::abs(m(3, 1)) + std::abs(m(3, 2)) > 1e-9 || std::abs(m(3, 3) - 1) > 1e-9)
    j[3].Fail("the last row must be 0 0 0 1");
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  // Re-orthonormalise (a file holds a few digits); the nearest rotation through the quaternion.
  t.linear() = Eigen::Quaterniond(rot).normalized().toRotationMatrix();
  t.translation() = m.topRightCorner<3, 1>();
  return t;
}

Eigen::Isometry3d MatrixFromJson(const nlohmann::json& j, const JsonPlace& where) {
  return MatrixFromJson(JsonIn(j, where));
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

DobotGeometry DobotGeometryFromJson(const JsonIn& j) {
  j.Object({"rear_arm_mm", "forearm_mm", "end_offset_x_mm", "end_offset_z_mm", "j2_axis_height_mm", "tool_offset_x_mm",
            "tool_offset_y_mm", "tool_offset_z_mm", "limits_deg"});
  DobotGeometry g;
  j.Get("rear_arm_mm", &g.rear_arm_mm, NumberRange::Positive(1e4));
  j.Get("forearm_mm", &g.forearm_mm, NumberRange::Positive(1e4));
  // Offsets of either sign.
  j.Get("end_offset_x_mm", &g.end_offset_x_mm, kArmMm);
  j.Get("end_offset_z_mm", &g.end_offset_z_mm, kArmMm);
  j.Get("j2_axis_height_mm", &g.j2_axis_height_mm, kArmMm);
  j.Get("tool_offset_x_mm", &g.tool_offset_x_mm, kArmMm);
  j.Get("tool_offset_y_mm", &g.tool_offset_y_mm, kArmMm);
  j.Get("tool_offset_z_mm", &g.tool_offset_z_mm, kArmMm);
  if (const auto l = j.Find("limits_deg")) {
    l->Object({"j1", "j2", "j3", "j4", "j3_convention"});
    auto pair = [&](const char* key, double* lo, double* hi) {
      const auto p = l->Find(key);
      if (!p) return;
      const std::vector<double> v = p->Numbers(2, NumberRange::Closed(-360, 360), "[min, max] in degrees");
      if (!(v[0] < v[1])) p->Fail("min (" + ShortNumber(v[0]) + ") must be below max (" + ShortNumber(v[1]) + ")");
      *lo = v[0];
      *hi = v[1];
    };
    pair("j1", &g.limits.j1_min, &g.limits.j1_max);
    pair("j2", &g.limits.j2_min, &g.limits.j2_max);
    pair("j3", &g.limits.j3_min, &g.limits.j3_max);
    pair("j4", &g.limits.j4_min, &g.limits.j4_max);
    if (const auto c = l->Find("j3_convention"))
      g.limits.j3_convention =
          c->OneOf({"absolute", "relative"}) == "absolute" ? J3Convention::kAbsolute : J3Convention::kRelative;
  }
  try {
    g.Check();
  } catch (const InputError& e) {
    j.Fail(e.what());
  }
  return g;
}

DobotGeometry DobotGeometryFromJson(const nlohmann::json& j, const JsonPlace& where) {
  return DobotGeometryFromJson(JsonIn(j, where));
}

ArmDescription ArmFromJson(const JsonIn& j) {
  j.Object({"kind", "geometry"});
  ArmDescription arm;
  const JsonIn kind = j["kind"];
  arm.kind = ArmKindFromString(kind.String(), kind.at().ToString());
  if (const auto g = j.Find("geometry"))
    arm.dobot = DobotGeometryFromJson(*g);
  else if (arm.kind == ArmKind::kDobotMagician)
    arm.dobot = DobotGeometry{};
  return arm;
}

Plane PlaneFromJson(const JsonIn& j) {
  j.Object({"normal", "offset_m"});
  const std::vector<double> n = j["normal"].Numbers(3, NumberRange::Any(1000), "[nx, ny, nz]");
  Plane p;
  p.normal = Eigen::Vector3d(n[0], n[1], n[2]);
  const double length = p.normal.norm();
  if (!(length > 1e-12)) j["normal"].Fail("has zero length");
  p.offset_m = j["offset_m"].Number(NumberRange::Any(1000)) / length;  // metres
  p.normal /= length;
  return p;
}

Plane PlaneFromJson(const nlohmann::json& j, const JsonPlace& where) { return PlaneFromJson(JsonIn(j, where)); }

std::array<double, 5> DistortionFromJson(const JsonIn& j) {
  // Coefficients of either sign (all zero: none); beyond 100 no lens is described.
  const std::vector<double> v = j.Numbers(5, NumberRange::Any(100), "[k1, k2, p1, p2, k3]");
  return {v[0], v[1], v[2], v[3], v[4]};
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
    j["table_plane_in_base"] = {
        {"normal",
         {c.table_plane_in_base->normal.x(), c.table_plane_in_base->normal.y(), c.table_plane_in_base->normal.z()}},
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

HandEyeCalibration CalibrationFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object({"format", "schema", "setup", "base_from_camera", "flange_from_marker", "flange_from_camera",
            "base_from_marker", "intrinsics", "distortion", "table_plane_in_base", "stddev", "rms_px", "rms_mm", "loo",
            "observability", "arm", "solver"});
  CheckFormatTag(json, kFormat, where);
  HandEyeCalibration c;
  c.setup = j["setup"].OneOf({"eye_to_hand", "eye_in_hand"}) == "eye_to_hand" ? HandEyeSetup::kEyeToHand
                                                                              : HandEyeSetup::kEyeInHand;
  if (c.setup == HandEyeSetup::kEyeToHand) {
    c.base_from_camera = MatrixFromJson(j["base_from_camera"]);
    c.flange_from_marker = MatrixFromJson(j["flange_from_marker"]);
  } else {
    c.flange_from_camera = MatrixFromJson(j["flange_from_camera"]);
    c.base_from_marker = MatrixFromJson(j["base_from_marker"]);
  }
  c.intrinsics = IntrinsicsFromJson(j["intrinsics"]);
  if (const auto d = j.Find("distortion")) c.distortion = DistortionFromJson(*d);
  if (const auto p = j.Find("table_plane_in_base"); p && !p->IsNull()) c.table_plane_in_base = PlaneFromJson(*p);
  // Report fields: errors of a fit are zero or positive (zero on exact synthetic data).
  const NumberRange error = NumberRange::NonNegative();
  if (const auto sd = j.Find("stddev"))
    for (const auto& [name, v] : sd->Members()) c.stddev[name] = v.Number(error);
  j.Get("rms_px", &c.rms_px, error);
  if (const auto r = j.Find("rms_mm")) c.rms_mm = r->Number(error);
  if (const auto l = j.Find("loo"); l && !l->IsNull()) {
    l->Object({"rms_px", "rms_mm", "per_view"});
    LeaveOneOut loo;
    loo.rms_px = (*l)["rms_px"].Number(error);
    loo.rms_mm = (*l)["rms_mm"].Number(error);
    if (const auto pv = l->Find("per_view"))
      for (const JsonIn& v : pv->Items()) {
        v.Object({"view", "rms_px", "rms_mm"});
        loo.per_view.push_back({v["view"].String(), v["rms_px"].Number(error), v["rms_mm"].Number(error)});
      }
    c.loo = loo;
  }
  if (const auto o = j.Find("observability")) {
    o->Object({"observable", "fixed", "unobservable", "eigenvalues", "condition"});
    Observability& ob = c.observability;
    o->Get("observable", &ob.observable);
    if (const auto f = o->Find("fixed")) ob.fixed = f->Strings();
    if (const auto u = o->Find("unobservable")) ob.unobservable = u->Strings();
    // The information's eigenvalues and their ratio span any magnitude (a condition of 1e12 is a real finding).
    if (const auto e = o->Find("eigenvalues"))
      for (const JsonIn& v : e->Items()) ob.eigenvalues.push_back(v.Number(NumberRange::Any(1e300)));
    o->Get("condition", &ob.condition, NumberRange::Any(1e300));
    if (!ob.observable) {
      std::string words;
      for (const auto& s : ob.unobservable) words += (words.empty() ? "" : "; ") + s;
      (*o)["observable"].Fail("false: the calibration is not observable (" + words + "); it cannot be used");
    }
  }
  if (const auto a = j.Find("arm")) c.arm = ArmFromJson(*a);
  if (const auto s = j.Find("solver")) c.solver = s->json();  // a free-form report
  return c;
}

HandEyeCalibration LoadCalibration(const std::filesystem::path& path) {
  return CalibrationFromJson(ReadJsonFile(path), path.string());
}

void SaveCalibration(const HandEyeCalibration& c, const std::filesystem::path& path) {
  WriteFileAtomic(path, ToJson(c).dump(2) + "\n");
}

}  // namespace grasp::calibrate
