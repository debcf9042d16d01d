// A learning-free grasp proposer from depth alone, the baseline that the learned detector must beat and the
// stage the main job runs before a model ships.
//
// 1. The table surface is fitted as a quadratic in pixel coordinates, d(u, v) = c0 + c1 u + c2 v + c3 u^2 + c4 uv
//    + c5 v^2, by RANSAC (inliers within table_tolerance_m) and least squares on the inliers, so the dominant
//    surface wins over objects, walls and a floor beyond the table. A quadratic covers both the z-depth of a tilted
//    plane and Cornell's range images (see DepthKind).
// 2. Pixels higher than max(min_height_m, 4 sigma of the table fit) above that surface form object blobs (holes
//    excluded; a closing joins thin objects broken by holes, an opening removes speckle). Blobs touching the image
//    border (walls, clutter outside the workspace) are dropped.
// 3. Each blob's minimum-area rectangle gives a grasp closing across its narrow side, the opening its width plus a
//    margin, ranked by blob area (largest first) since the larger blob is more often the labelled object; with a
//    gripper model, blobs too wide for it come last.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/dataset.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/predictions.h>

namespace grasp {

struct DepthBlobOptions {
  double min_height_m = 0.004;  // above the fitted table surface
  int min_area_px = 60;
  double table_tolerance_m = 0.006;  // RANSAC inlier band of the table surface
  int ransac_iterations = 300;
  double opening_scale = 1.2;  // opening = scale * narrow side + margin
  double opening_margin_px = 6;
  double plate_fraction = 0.5;  // rectangle h as a fraction of the opening
  int max_candidates = 10;
  // When both are set, blobs whose narrow side (at the blob's median depth) is wider than the gripper opens are
  // ranked after every blob that fits: focal length in pixels and the gripper's maximum opening in metres.
  double focal_px = 0;
  double gripper_max_opening_m = 0;
  void Check() const;
};

struct DepthBlobResult {
  std::vector<GraspRect> grasps;  // best first
  cv::Mat height_m;               // CV_32F height above the fitted surface (0 at holes)
  cv::Mat mask;                   // CV_8U object mask
  double surface_rms_m = 0;       // robust sigma of the quadratic surface fit's residuals
};

// Throws InputError when the depth holds too few valid pixels to fit a surface.
DepthBlobResult DetectDepthBlobs(const cv::Mat& depth_m, const DepthBlobOptions& opt = {});

}  // namespace grasp
