// Pinhole camera intrinsics (no distortion) and the JSON object every `--intrinsics` file holds (camera_io.h):
//   {"fx": ..., "fy": ..., "cx": ..., "cy": ..., "width": ..., "height": ...}   (pixels)
// Camera frame: OpenCV convention, x right, y down, z forward, metres.
#pragma once

#include <filesystem>
#include <string>

#include <Eigen/Core>

namespace grasp {

// What a depth value measures.
enum class DepthKind {
  kZ,      // z-depth along the optical axis (RealSense, synthetic scenes)
  kRange,  // Euclidean distance from the camera centre along the pixel's ray (Cornell's d.tiff)
  kUnknown,
};
std::string ToString(DepthKind k);
DepthKind DepthKindFromString(const std::string& s);  // "z", "range", "unknown"; throws on anything else

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;
  int width = 0, height = 0;

  // Throws InputError naming `where` when a value is not usable (non-positive focal length or size, ...).
  void Check(const std::string& where = "intrinsics") const;
  Eigen::Vector2d Project(const Eigen::Vector3d& p_in_camera) const;
  // Point at z-depth `z_m` through pixel (u, v).
  Eigen::Vector3d BackProject(double u, double v, double z_m) const;
  // Unit ray through pixel (u, v).
  Eigen::Vector3d Ray(double u, double v) const;
  // Converts a Euclidean range along the pixel's ray to z-depth.
  double RangeToZ(double u, double v, double range_m) const;

  // A RealSense D435 colour stream at 640x480 (nominal values).
  static Intrinsics RealSenseD435();
  // Nominal Kinect v1 at 640x480, as commonly assumed for Cornell (no intrinsics were published; approximate).
  static Intrinsics NominalKinect();
};

}  // namespace grasp
