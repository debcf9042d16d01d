#include <grasp/core/camera.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp {

std::string ToString(DepthKind k) {
  switch (k) {
    case DepthKind::kZ:
      return "z";
    case DepthKind::kRange:
      return "range";
    default:
      return "unknown";
  }
}

DepthKind DepthKindFromString(const std::string& s) {
  if (s == "z") return DepthKind::kZ;
  if (s == "range") return DepthKind::kRange;
  if (s == "unknown") return DepthKind::kUnknown;
  throw InputError("depth kind \"" + s + "\" is not one of z, range, unknown");
}

void Intrinsics::Check(const std::string& where) const {
  auto bad = [&](const std::string& what) { throw InputError(where + ": " + what); };
  if (!(std::isfinite(fx) && fx > 0)) bad("fx must be a positive number");
  if (!(std::isfinite(fy) && fy > 0)) bad("fy must be a positive number");
  if (!std::isfinite(cx) || !std::isfinite(cy)) bad("cx and cy must be finite");
  if (width <= 0 || height <= 0) bad("width and height must be positive");
}

Eigen::Vector2d Intrinsics::Project(const Eigen::Vector3d& p) const {
  return {fx * p.x() / p.z() + cx, fy * p.y() / p.z() + cy};
}

Eigen::Vector3d Intrinsics::BackProject(double u, double v, double z) const {
  return {(u - cx) / fx * z, (v - cy) / fy * z, z};
}

Eigen::Vector3d Intrinsics::Ray(double u, double v) const { return BackProject(u, v, 1.0).normalized(); }

double Intrinsics::RangeToZ(double u, double v, double range_m) const { return range_m * Ray(u, v).z(); }

Intrinsics Intrinsics::RealSenseD435() {
  // D435 colour sensor at 640x480: about 69 x 42 degrees field of view.
  return {615.0, 615.0, 320.0, 240.0, 640, 480};
}

Intrinsics Intrinsics::NominalKinect() { return {585.6, 585.6, 320.0, 240.0, 640, 480}; }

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
