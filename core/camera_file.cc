#include <grasp/core/camera_file.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp {

std::string ToString(IntrinsicsSource s) { return s == IntrinsicsSource::kNominal ? "nominal" : "calibrated"; }

bool CameraFile::HasDistortion() const {
  return distortion && std::any_of(distortion->begin(), distortion->end(), [](double k) { return k != 0; });
}

std::array<double, 5> CameraFile::DistortionOrZero() const {
  return distortion ? *distortion : std::array<double, 5>{0, 0, 0, 0, 0};
}

CameraFile CameraFile::Of(const Intrinsics& k, const std::optional<std::array<double, 5>>& distortion) {
  CameraFile c;
  c.intrinsics = k;
  c.distortion = distortion;
  return c;
}

cv::Mat CameraFile::K() const {
  return (cv::Mat_<double>(3, 3) << intrinsics.fx, 0, intrinsics.cx, 0, intrinsics.fy, intrinsics.cy, 0, 0, 1);
}

cv::Mat CameraFile::D() const {
  const std::array<double, 5> d = DistortionOrZero();
  return (cv::Mat_<double>(1, 5) << d[0], d[1], d[2], d[3], d[4]);
}

Eigen::Vector2d CameraFile::Project(const Eigen::Vector3d& p) const {
  Eigen::Vector2d uv;
  ProjectT(p.data(), uv.data());
  return uv;
}

}  // namespace grasp
