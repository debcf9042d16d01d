#include <grasp/core/camera.h>

#include <cmath>

#include <grasp/core/io_util.h>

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

}  // namespace grasp
