// The JSON of a camera's intrinsics (camera_io.h): writing them, and reading them with every value checked.
#include <grasp/core/camera_io.h>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>

namespace grasp {

nlohmann::json ToJson(const Intrinsics& k) {
  return {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"width", k.width}, {"height", k.height}};
}

Intrinsics IntrinsicsFromJson(const JsonIn& j) {
  j.Object();
  Intrinsics k;
  k.width = j["width"].Int(NumberRange::Closed(1, 100000));
  k.height = j["height"].Int(NumberRange::Closed(1, 100000));
  k.fx = j["fx"].Number(NumberRange::Positive());
  k.fy = j["fy"].Number(NumberRange::Positive());
  // The principal point inside the image: 0 or a negative value is a slip (a crop's offset, a missing key's 0).
  k.cx = j["cx"].Number({0, static_cast<double>(k.width), true, true});
  k.cy = j["cy"].Number({0, static_cast<double>(k.height), true, true});
  return k;
}

Intrinsics IntrinsicsFromJson(const nlohmann::json& j, const JsonPlace& where) {
  return IntrinsicsFromJson(JsonIn(j, where));
}

Intrinsics LoadIntrinsics(const std::filesystem::path& path) {
  const nlohmann::json j = ReadJsonFile(path);
  return IntrinsicsFromJson(j, path.string());
}

}  // namespace grasp
