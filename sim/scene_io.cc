// Scenes to and from JSON (synth_io.h: scene.json's "scenes" entries).
#include <grasp/sim/synth_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/camera_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::sim {

using Eigen::AngleAxisd;
using Eigen::Isometry3d;
using Eigen::Vector3d;

// ---------------------------------------------------------------------------------------------------------------
// JSON

namespace {

nlohmann::json Vec(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }
nlohmann::json Mat4(const Isometry3d& T) {
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) rows.push_back({T(r, 0), T(r, 1), T(r, 2), T(r, 3)});
  return rows;
}
Vector3d VecFrom(const JsonIn& j, const NumberRange& r = NumberRange::Any(100)) {
  const std::vector<double> v = j.Numbers(3, r, "[x, y, z]");
  return {v[0], v[1], v[2]};
}
// A 4x4 rigid transform (metres; written by ToJson, so its rotation is orthonormal to the digits written).
Isometry3d Mat4From(const JsonIn& j) {
  j.Array(4, "a 4x4 matrix (4 rows of 4 numbers)");
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r) {
    const std::vector<double> row = j[r].Numbers(4, NumberRange::Any(100), "a row of 4 numbers");
    for (int c = 0; c < 4; ++c) m(r, c) = row[c];
  }
  const Eigen::Matrix3d rot = m.topLeftCorner<3, 3>();
  if ((rot.transpose() * rot - Eigen::Matrix3d::Identity()).norm() > 1e-5 || rot.determinant() < 0)
    j.Fail("the upper-left 3x3 block is not a rotation");
  if (m.row(3).cwiseAbs().sum() - std::abs(m(3, 3)) > 1e-9 || std::abs(m(3, 3) - 1) > 1e-9)
    j[3].Fail("the last row must be 0 0 0 1");
  Isometry3d T = Isometry3d::Identity();
  T.matrix() = m;
  return T;
}

}  // namespace

nlohmann::json ToJson(const SynthScene& s) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : s.objects) {
    nlohmann::json prims = nlohmann::json::array(), fams = nlohmann::json::array();
    for (const auto& p : o.primitives) {
      if (p.type == Primitive::Type::kBox)
        prims.push_back(
            {{"type", "box"}, {"table_from_primitive", Mat4(p.table_from_primitive)}, {"size_m", Vec(p.size_m)}});
      else
        prims.push_back({{"type", "cylinder"},
                         {"table_from_primitive", Mat4(p.table_from_primitive)},
                         {"radius_m", p.radius_m},
                         {"length_m", p.length_m}});
    }
    for (const auto& f : o.families) {
      nlohmann::json fj = {{"type", f.type == GraspFamily::Type::kParallel ? "parallel" : "revolute"},
                           {"width_m", f.width_m},
                           {"opening_m", f.opening_m},
                           {"grasp_height_m", f.grasp_height_m},
                           {"top_height_m", f.top_height_m}};
      if (f.type == GraspFamily::Type::kParallel) {
        fj["center_from_m"] = Vec(f.center_from_m);
        fj["center_to_m"] = Vec(f.center_to_m);
        fj["closing_axis"] = Vec(f.closing_axis);
      } else {
        fj["center_m"] = Vec(f.center_from_m);
      }
      fams.push_back(fj);
    }
    objects.push_back({{"object_id", o.object_id},
                       {"kind", o.kind},
                       {"albedo_rgb", Vec(o.albedo)},
                       {"primitives", prims},
                       {"families", fams}});
  }
  return {{"id", s.id},
          {"seed", s.seed},
          {"intrinsics", ToJson(s.intrinsics)},
          {"table_from_camera", Mat4(s.table_from_camera)},
          {"camera_from_table", Mat4(s.table_from_camera.inverse())},
          {"light_dir_in_table", Vec(s.light_dir)},
          {"objects", objects}};
}

SynthScene SynthSceneFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object({"id", "seed", "intrinsics", "table_from_camera", "camera_from_table", "light_dir_in_table", "objects"});
  SynthScene s;
  s.id = j["id"].NonEmptyString();
  j.Get("seed", &s.seed);
  s.intrinsics = IntrinsicsFromJson(j["intrinsics"]);
  s.table_from_camera = Mat4From(j["table_from_camera"]);
  if (const auto l = j.Find("light_dir_in_table")) s.light_dir = VecFrom(*l, NumberRange::Any(1.01));
  // Metres of a tabletop scene: sizes positive, at most 10 m; positions within 100 m.
  const NumberRange size = NumberRange::Positive(10);
  for (const JsonIn& oj : j["objects"].Items()) {
    oj.Object({"object_id", "kind", "albedo_rgb", "primitives", "families"});
    SynthObject o;
    o.object_id = oj["object_id"].Int(NumberRange::NonNegative());
    o.kind = oj["kind"].String();
    if (const auto a = oj.Find("albedo_rgb")) o.albedo = VecFrom(*a, NumberRange::Closed(0, 1));
    for (const JsonIn& pj : oj["primitives"].Items()) {
      pj.Object({"type", "table_from_primitive", "size_m", "radius_m", "length_m"});
      Primitive p;
      p.table_from_primitive = Mat4From(pj["table_from_primitive"]);
      if (pj["type"].OneOf({"box", "cylinder"}) == "box") {
        p.type = Primitive::Type::kBox;
        p.size_m = VecFrom(pj["size_m"], size);
      } else {
        p.type = Primitive::Type::kCylinder;
        p.radius_m = pj["radius_m"].Number(size);
        p.length_m = pj["length_m"].Number(size);
      }
      o.primitives.push_back(p);
    }
    for (const JsonIn& fj : oj["families"].Items()) {
      fj.Object({"type", "width_m", "opening_m", "grasp_height_m", "top_height_m", "center_from_m", "center_to_m",
                 "closing_axis", "center_m"});
      GraspFamily f;
      f.width_m = fj["width_m"].Number(size);
      f.opening_m = fj["opening_m"].Number(size);
      f.grasp_height_m = fj["grasp_height_m"].Number(size);
      f.top_height_m = fj["top_height_m"].Number(size);
      if (fj["type"].OneOf({"parallel", "revolute"}) == "parallel") {
        f.type = GraspFamily::Type::kParallel;
        f.center_from_m = VecFrom(fj["center_from_m"]);
        f.center_to_m = VecFrom(fj["center_to_m"]);
        f.closing_axis = VecFrom(fj["closing_axis"], NumberRange::Any(1.01));
      } else {
        f.type = GraspFamily::Type::kRevolute;
        f.center_from_m = f.center_to_m = VecFrom(fj["center_m"]);
      }
      o.families.push_back(f);
    }
    s.objects.push_back(std::move(o));
  }
  return s;
}

}  // namespace grasp::sim
