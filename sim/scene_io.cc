// Scenes to and from JSON (scene.json's "scenes" entries).
#include <grasp/sim/synth.h>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>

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
Vector3d VecFrom(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }
Isometry3d Mat4From(const nlohmann::json& j) {
  Isometry3d T = Isometry3d::Identity();
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) T.matrix()(r, c) = j.at(r).at(c).get<double>();
  return T;
}

}  // namespace

nlohmann::json ToJson(const SynthScene& s) {
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : s.objects) {
    nlohmann::json prims = nlohmann::json::array(), fams = nlohmann::json::array();
    for (const auto& p : o.primitives) {
      if (p.type == Primitive::Type::kBox)
        prims.push_back({{"type", "box"}, {"table_from_primitive", Mat4(p.table_from_primitive)},
                         {"size_m", Vec(p.size_m)}});
      else
        prims.push_back({{"type", "cylinder"}, {"table_from_primitive", Mat4(p.table_from_primitive)},
                         {"radius_m", p.radius_m}, {"length_m", p.length_m}});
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
    objects.push_back({{"object_id", o.object_id}, {"kind", o.kind}, {"albedo_rgb", Vec(o.albedo)},
                       {"primitives", prims}, {"families", fams}});
  }
  return {{"id", s.id},
          {"seed", s.seed},
          {"intrinsics", ToJson(s.intrinsics)},
          {"table_from_camera", Mat4(s.table_from_camera)},
          {"camera_from_table", Mat4(s.table_from_camera.inverse())},
          {"light_dir_in_table", Vec(s.light_dir)},
          {"objects", objects}};
}

SynthScene SynthSceneFromJson(const nlohmann::json& j, const std::string& where) {
  SynthScene s;
  try {
    s.id = j.at("id").get<std::string>();
    s.seed = j.value("seed", uint64_t{0});
    s.intrinsics = IntrinsicsFromJson(j.at("intrinsics"), where + ": " + s.id);
    s.table_from_camera = Mat4From(j.at("table_from_camera"));
    if (j.contains("light_dir_in_table")) s.light_dir = VecFrom(j["light_dir_in_table"]);
    for (const auto& oj : j.at("objects")) {
      SynthObject o;
      o.object_id = oj.at("object_id").get<int>();
      o.kind = oj.at("kind").get<std::string>();
      if (oj.contains("albedo_rgb")) o.albedo = VecFrom(oj["albedo_rgb"]);
      for (const auto& pj : oj.at("primitives")) {
        Primitive p;
        p.table_from_primitive = Mat4From(pj.at("table_from_primitive"));
        if (pj.at("type") == "box") {
          p.type = Primitive::Type::kBox;
          p.size_m = VecFrom(pj.at("size_m"));
        } else {
          p.type = Primitive::Type::kCylinder;
          p.radius_m = pj.at("radius_m").get<double>();
          p.length_m = pj.at("length_m").get<double>();
        }
        o.primitives.push_back(p);
      }
      for (const auto& fj : oj.at("families")) {
        GraspFamily f;
        f.width_m = fj.at("width_m").get<double>();
        f.opening_m = fj.at("opening_m").get<double>();
        f.grasp_height_m = fj.at("grasp_height_m").get<double>();
        f.top_height_m = fj.at("top_height_m").get<double>();
        if (fj.at("type") == "parallel") {
          f.type = GraspFamily::Type::kParallel;
          f.center_from_m = VecFrom(fj.at("center_from_m"));
          f.center_to_m = VecFrom(fj.at("center_to_m"));
          f.closing_axis = VecFrom(fj.at("closing_axis"));
        } else {
          f.type = GraspFamily::Type::kRevolute;
          f.center_from_m = f.center_to_m = VecFrom(fj.at("center_m"));
        }
        o.families.push_back(f);
      }
      s.objects.push_back(std::move(o));
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": malformed scene: " + e.what());
  }
  return s;
}

}  // namespace grasp::sim
