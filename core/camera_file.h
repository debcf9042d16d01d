// The toolkit's one camera type, and the camera file every command that reads frames takes (`--camera K.json`):
// the intrinsics (core/camera.h's pinhole part), optional lens distortion with its projection (the one plumb_bob
// formula of the tree: frames are undistorted, marker corners projected and the hand-eye costs differentiated
// through it), how the depth images are scaled and what they measure, and whether the intrinsics were calibrated.
// camera_file_io.h reads and writes it; calibrate/ imports other tools' camera files into it.
//
//   {"format": "grasp-camera/1",
//    "fx": 615.0, "fy": 615.0, "cx": 320.0, "cy": 240.0, "width": 640, "height": 480,      (pixels; required)
//    "distortion": [k1, k2, p1, p2, k3],       optional, OpenCV's plumb_bob (Brown-Conrady) order; absent = none
//    "depth_scale_m_per_unit": 0.001,          optional: metres = stored value x scale (a RealSense PNG: 0.001)
//    "depth_kind": "z",                        optional: "z" (along the optical axis, default) or "range"
//    "intrinsics": "calibrated"}               optional: "calibrated" (default) or "nominal" (a model's defaults)
//
// Today's intrinsics files ({"fx", "fy", "cx", "cy", "width", "height"}) are camera files with every optional key
// absent. Keys holding text that this format does not define ("source_of_K", "note", ...) are notes, kept and
// otherwise ignored; an unknown key holding anything else (a number, a list) is an error naming it, so that a
// misspelt "depth_scale" is never silently dropped.
//
// With no depth scale, a 16-bit PNG is read as millimetres and a float TIFF or .npy as metres; the frame says so
// ("assumed"). A frame whose median valid depth falls outside 0.1-5 m is an error naming the file: the scale is
// wrong for it (a 0.1 mm PNG read as mm puts a table 4.5 m away) or it is not a depth image of a table scene.
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/core/image_io.h>

namespace grasp {

enum class IntrinsicsSource { kCalibrated, kNominal };
std::string ToString(IntrinsicsSource s);

struct CameraFile {
  Intrinsics intrinsics;
  std::optional<std::array<double, 5>> distortion;  // k1, k2, p1, p2, k3
  std::optional<double> depth_scale_m_per_unit;
  DepthKind depth_kind = DepthKind::kZ;
  IntrinsicsSource source = IntrinsicsSource::kCalibrated;
  std::map<std::string, std::string> notes;        // text keys the format does not define
  bool HasDistortion() const;                      // a distortion with any non-zero coefficient
  std::array<double, 5> DistortionOrZero() const;  // the coefficients, all zero when there is none
  // A camera of these intrinsics (and distortion, when given); every other field at its default.
  static CameraFile Of(const Intrinsics& k, const std::optional<std::array<double, 5>>& distortion = std::nullopt);

  // OpenCV's camera matrix (3x3) and distortion (1x5, zeros when none), CV_64F.
  cv::Mat K() const;
  cv::Mat D() const;
  // Projects a point in the camera frame (z > 0) to its pixel in the recorded, distorted image. ProjectT is the same
  // formula for any scalar type (Ceres' jets in calibrate/'s costs): p is x, y, z; uv receives u, v.
  Eigen::Vector2d Project(const Eigen::Vector3d& p_in_camera) const;
  template <typename T>
  void ProjectT(const T* p, T* uv) const;
};

template <typename T>
void CameraFile::ProjectT(const T* p, T* uv) const {
  const std::array<double, 5> d = DistortionOrZero();
  const T x = p[0] / p[2], y = p[1] / p[2];
  const T r2 = x * x + y * y;
  const T radial = T(1) + d[0] * r2 + d[1] * r2 * r2 + d[4] * r2 * r2 * r2;
  const T xd = x * radial + T(2 * d[2]) * x * y + T(d[3]) * (r2 + T(2) * x * x);
  const T yd = y * radial + T(d[2]) * (r2 + T(2) * y * y) + T(2 * d[3]) * x * y;
  uv[0] = T(intrinsics.fx) * xd + T(intrinsics.cx);
  uv[1] = T(intrinsics.fy) * yd + T(intrinsics.cy);
}

inline constexpr const char* kCameraFormat = "grasp-camera/1";

// The range of median valid depths a frame of a table scene may have.
inline constexpr double kMinMedianDepthM = 0.1, kMaxMedianDepthM = 5.0;

struct DepthFrame {
  cv::Mat depth_m;                // CV_32F metres, 0 = no measurement, undistorted when the camera has distortion
  double scale_m_per_unit = 1.0;  // what one stored unit was read as
  bool scale_assumed = false;     // no depth_scale_m_per_unit was given: the file type's default was used
  std::string stored_as;          // "uint16 png", "float32 tiff", "float32 npy", ...
  double median_depth_m = 0;      // over valid pixels
  std::string Describe() const;   // "uint16 png x 0.001 m (assumed), median 0.52 m"
};

// Reads a depth image (16-bit PNG, float/16-bit TIFF, .npy) through a camera file (`camera` may be null: default
// scales, no size check). Throws InputError naming the file when it cannot be read, when its size differs from the
// camera's, when it has no valid pixel, or when its median valid depth is outside 0.1-5 m.
DepthFrame ReadDepthFrame(const std::filesystem::path& path, const CameraFile* camera);

// Removes lens distortion from an image of the camera (colour: bilinear; depth: nearest, so that no depth between
// an object and the table is invented); the intrinsics stay the same. Returns the input when there is no distortion.
cv::Mat Undistort(const cv::Mat& image, const CameraFile& camera, bool is_depth);

}  // namespace grasp
