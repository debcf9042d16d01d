#include <grasp/pipeline/frame_inspection.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/text.h>

namespace grasp::pipeline {

FrameInspection InspectFrame(const Frame& frame, const refine::TablePlaneOptions& table) {
  FrameInspection f;
  f.id = frame.paths.id;
  f.width = frame.depth.depth_m.cols;
  f.height = frame.depth.depth_m.rows;
  f.depth = frame.depth.Describe();
  f.depth_scale_assumed = frame.depth.scale_assumed;
  f.valid_fraction = static_cast<double>(cv::countNonZero(frame.depth.depth_m > 0)) / frame.depth.depth_m.total();
  f.intrinsics = frame.camera.source;
  f.distortion = frame.camera.HasDistortion();
  f.has_color = !frame.bgr.empty();
  f.has_mask = !frame.mask.empty();
  if (f.has_mask) {
    // Dex-Net's masks mark every object with the same value: the objects are the mask's connected parts (of at
    // least kMinObjectPx pixels, so that specks of segmentation noise are not counted).
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(frame.mask > 0, labels, stats, centroids, 8);
    for (int i = 1; i < n; ++i) f.mask_objects += stats.at<int>(i, cv::CC_STAT_AREA) >= kMinObjectPx;
  }
  try {
    f.table = refine::FitTablePlane(frame.depth.depth_m, frame.camera.intrinsics, table);
    // The optical axis (0, 0, 1) t meets n . p + d = 0 at t = -d / n_z.
    const Plane& p = f.table->plane;
    if (std::abs(p.normal.z()) > 1e-6) f.table_distance_m = -p.offset_m / p.normal.z();
  } catch (const InputError& e) {
    f.table_error = e.what();
  }
  return f;
}

std::string FormatFrameRow(const FrameInspection& f) {
  std::string row = Printf("%-28s %4dx%-4d %-46s valid %5.1f %%  %s", f.id.c_str(), f.width, f.height, f.depth.c_str(),
                           100 * f.valid_fraction, ToString(f.intrinsics).c_str());
  if (f.table)
    row += Printf("  table %.3f m, rms %.1f mm, inliers %.0f %%", f.table_distance_m.value_or(NAN),
                  1000 * f.table->rms_m, 100 * f.table->inlier_fraction);
  else
    row += Printf("  no table: %s", f.table_error.c_str());
  if (f.has_mask) row += Printf("  mask: %d objects", f.mask_objects);
  return row;
}

}  // namespace grasp::pipeline
