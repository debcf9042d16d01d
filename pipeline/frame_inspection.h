// What a real RGB-D frame holds before anything is detected on it: its size, how its depth was read, how much of
// it is valid, and the table the refiner will stand its grasps on (plane fit residual and inliers).
#pragma once

#include <optional>
#include <string>

#include <grasp/core/frame_folder.h>
#include <grasp/refine/depth_geometry.h>

namespace grasp::pipeline {

inline constexpr int kMinObjectPx = 50;

struct FrameInspection {
  std::string id;
  int width = 0, height = 0;
  std::string depth;  // DepthFrame::Describe()
  bool depth_scale_assumed = false;
  double valid_fraction = 0;  // of the depth pixels
  IntrinsicsSource intrinsics = IntrinsicsSource::kCalibrated;
  bool distortion = false;  // the camera file has a non-zero distortion (frames were undistorted)
  bool has_color = false, has_mask = false;
  int mask_objects = 0;                           // connected parts of the mask of at least kMinObjectPx pixels
  std::optional<refine::TablePlaneResult> table;  // unset when no plane holds 20 % of the valid pixels
  std::string table_error;                        // why, then
  // Distance from the camera centre to the table along the optical axis (metres), where the table was found.
  std::optional<double> table_distance_m;
};

FrameInspection InspectFrame(const Frame& frame, const refine::TablePlaneOptions& table = {});

// One row of `grasp frames`' table (no newline): id, size, depth, valid share, intrinsics, the table or why there is
// none, the mask's objects.
std::string FormatFrameRow(const FrameInspection& f);

}  // namespace grasp::pipeline
