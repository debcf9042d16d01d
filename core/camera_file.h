// One camera file for every command that reads frames (`--camera K.json`): the intrinsics, optional lens
// distortion, how the depth images are scaled and what they measure, and whether the intrinsics were calibrated.
// camera_file_io.h reads and writes it.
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
  std::map<std::string, std::string> notes;  // text keys the format does not define
  bool HasDistortion() const;                // a distortion with any non-zero coefficient
};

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
