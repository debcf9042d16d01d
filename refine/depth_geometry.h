// Depth geometry for grasp refinement: hole filling, edge-preserving smoothing, surface normals, depth edges and
// their distance transform, and the table plane with every pixel's height above it.
//
// Input depth is CV_32F metres, 0 = no measurement (detect/image_io.h). Geometry needs z-depth: a range image
// (Cornell) is converted with the intrinsics first (ToZDepth); for Cornell, whose intrinsics were never published,
// the nominal Kinect intrinsics make the result approximate.
#pragma once

#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <grasp/core/plane.h>
#include <grasp/core/camera.h>
#include <grasp/core/image_io.h>

namespace grasp::refine {

// Converts a range image to z-depth through each pixel's ray (a z-depth image is returned unchanged).
cv::Mat ToZDepth(const cv::Mat& depth_m, DepthKind kind, const Intrinsics& K);

// Fills holes (0) from the nearest valid pixels to the left and right on the row (else above and below in the
// column): where the two sides agree the hole is a dropout inside one surface and takes their mean; where they
// differ it is a stereo shadow at an edge and takes the farther side, the background it hides (an average across
// the edge would invent a surface that is not there). Returns the filled depth; `hole_mask` (CV_8U, 255 at
// filled pixels) is set when given. Throws InputError when the image holds no valid pixel.
cv::Mat FillHoles(const cv::Mat& depth_m, cv::Mat* hole_mask = nullptr);

// Edge-preserving smoothing: a bilateral filter whose range sigma is in metres (depth steps larger than a few sigma
// are kept sharp).
cv::Mat SmoothDepth(const cv::Mat& depth_m, double sigma_space_px = 2.0, double sigma_range_m = 0.004);

// Unit surface normals (CV_32FC3, camera frame, pointing towards the camera): the least-squares plane through the
// back-projected points of a (2 radius + 1)^2 window, leaving out neighbours more than max_jump_m away in depth
// (another surface across an edge). (0, 0, 0) where too few points remain or they lie on a line.
cv::Mat ComputeNormals(const cv::Mat& z_depth_m, const Intrinsics& K, int radius_px = 3, double max_jump_m = 0.01);

// Depth edges: pixels where the depth jumps to a neighbour by more than max(min_jump_m, relative_jump * z).
// Returns CV_8U (255 on the nearer side of each jump, where an object's boundary is).
cv::Mat DepthEdges(const cv::Mat& z_depth_m, double min_jump_m = 0.006, double relative_jump = 0.01);
// Distance in pixels to the nearest edge pixel (CV_32F; exact Euclidean distance transform).
cv::Mat EdgeDistance(const cv::Mat& edges);

// The table plane (core/plane.h), its normal pointing towards the camera.
using grasp::Plane;

struct TablePlaneOptions {
  double inlier_tolerance_m = 0.004;
  int iterations = 300;
  int stride_px = 4;  // sample every stride-th pixel
  uint64_t seed = 1;
  // Sample only the central part of the image (this fraction of its width and height): where a range image with
  // approximate intrinsics (Cornell) bends the table, the part under the objects is still nearly flat.
  double roi_fraction = 1.0;
};

struct TablePlaneResult {
  Plane plane;
  double inlier_fraction = 0;  // of the sampled valid pixels
  double rms_m = 0;            // of the inliers' distances
};

// Robust plane fit (RANSAC over 3-point planes, then least squares on the inliers) to the back-projected points.
// The table is the dominant plane in a tabletop view. Throws InputError when fewer than 20 % of the valid pixels
// lie on one plane (no table in view): a height map would then be meaningless.
TablePlaneResult FitTablePlane(const cv::Mat& z_depth_m, const Intrinsics& K, const TablePlaneOptions& opt = {});

// Effective intrinsics of a range image whose camera's intrinsics were never published (Cornell): the focal length
// (fx = fy) and principal point under which the back-projected table is a plane. A range image's pixel holds
// r = |p|, p = r ray(u, v), ray(u, v) = (x, y, 1) / |(x, y, 1)|, x = (u - cx) / f, y = (v - cy) / f; a table plane
// n . p + d = 0 then predicts r(u, v) = -d / (n . ray(u, v)). Through wrong intrinsics the table bends (Cornell's
// nominal Kinect values leave centimetres); fitting (f, cx, cy) with the plane straightens it. Objects on the table
// are outliers (a Cauchy loss). The result is an effective model for the geometry, not a calibration: it says how
// the range image must be read for its table to be flat, and the metric results on it stay approximate.
struct RangeIntrinsicsOptions {
  int stride_px = 6;            // sample every stride-th pixel
  double loss_scale_m = 0.003;  // Cauchy scale of the range residual
  int max_iterations = 200;
  double min_focal_px = 100, max_focal_px = 5000;
  double within_m = 0.005;  // a sample fits the plane when its residual is below this
  void Check() const;
};

struct RangeIntrinsicsFit {
  Intrinsics intrinsics;  // the effective intrinsics (fx = fy)
  Plane table;            // the table in the camera frame of these intrinsics
  bool converged = false;
  double median_residual_before_m = 0, median_residual_after_m = 0;  // |r - r_plane| over the samples
  double within_before = 0, within_after = 0;                        // fraction of samples within within_m
  bool Improved() const { return converged && within_after > within_before; }
};

// One range image: starts from `start` and a robust plane fit through it (the central half of the image).
// Throws InputError when the image holds too few valid pixels or no plane to start from.
RangeIntrinsicsFit FitRangeIntrinsics(const cv::Mat& range_m, const Intrinsics& start,
                                      const RangeIntrinsicsOptions& opt = {});

struct DatasetRangeIntrinsics {
  Intrinsics intrinsics;                 // per-parameter median over the images whose fit improved the table
  std::vector<RangeIntrinsicsFit> fits;  // per image, in input order
  int used = 0;                          // how many of them the median is over
};

// A dataset's range images from one fixed camera: each fitted alone, the intrinsics their median. Throws
// InputError when no image's fit flattens its table (the intrinsics cannot be determined from these images).
DatasetRangeIntrinsics EstimateDatasetRangeIntrinsics(const std::vector<cv::Mat>& range_images, const Intrinsics& start,
                                                      const RangeIntrinsicsOptions& opt = {});

// Height of every pixel's point above the plane (CV_32F metres, positive towards the camera; 0 at holes).
cv::Mat HeightAboveTable(const cv::Mat& z_depth_m, const Intrinsics& K, const Plane& table);

}  // namespace grasp::refine
