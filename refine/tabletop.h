// Objects on the table, found from depth alone (no masks, nothing learned): a workspace filter for detections on
// real frames. The pixels that stand above the fitted table plane are grouped into connected components; a
// component (cut apart where the surface is steep: an object's sides) is an object on the table when its footprint is large enough, it does not touch the image border (the
// robot, a bin's walls, clutter beside the table run out of the frame) and the ring of pixels around it is mostly
// table or other objects, not the floor below the table's edge.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/core/plane.h>

namespace grasp::refine {

struct TabletopOptions {
  double min_height_m = 0.010;       // above the plane: an object (sensor noise stays below this at 0.3-1.5 m)
  double max_height_m = 0.50;        // higher: not an object on the table (a robot arm in view)
  double table_band_m = 0.008;       // |height| below this: the table
  double min_footprint_m2 = 2.0e-4;  // smaller components are noise (about 14 x 14 mm)
  double ring_m = 0.008;             // width of the ring inspected around a component
  double max_slope = 2.0;            // surfaces steeper than this (height per horizontal metre, over 3 pixels) are
                                     // cut: objects that touch in the image (a can against a box, a box's side
                                     // seen obliquely against the robot beside it) stay apart
  double min_ring_support = 0.5;     // share of the ring's valid pixels that must be table or object
  int border_px = 2;                 // a component within this many pixels of the border touches it
  void Check() const;                // throws InputError naming the option that is out of range
};

struct TabletopObject {
  int label = 0;  // its value in TabletopSegmentation::labels
  int pixels = 0;
  cv::Rect box;
  Eigen::Vector2d centroid_px = Eigen::Vector2d::Zero();
  double max_height_m = 0;
};

struct TabletopSegmentation {
  cv::Mat labels;                       // CV_32S: 0 where no object on the table, else TabletopObject::label
  std::vector<TabletopObject> objects;  // largest first
  double px_per_m = 0;                  // at the table (f / distance): the scale the metric options were read at
  int dropped_small = 0, dropped_border = 0, dropped_off_table = 0, dropped_tall = 0;
  // The object label at a pixel (rounded); 0 outside the image or off the objects.
  int LabelAt(double x, double y) const;
  std::string Summary() const;  // one line for people
};

// `height_m`: each pixel's height above `table` (HeightAboveTable; CV_32F); `valid`: CV_8U, non-zero where the
// sensor measured depth (holes, filled for the height map, are neither table nor object here). `K` and `table`
// give the pixel scale at the table for the metric options.
TabletopSegmentation SegmentTabletop(const cv::Mat& height_m, const cv::Mat& valid, const Intrinsics& K,
                                     const Plane& table, const TabletopOptions& options = {});

// Grasp proposals for one object of `seg`, from its footprint alone (nothing learned): the footprint's principal
// axes (image moments of its pixels); a rectangle at the centroid closing across the minor axis, its width the
// footprint's extent along that axis plus `margin_px` a side, and the same turned by +-30 degrees; when the extent
// along the major axis is at most `max_width_px`, one closing along it too. h is half the width (at least 8 px).
// For the refiner to start from where a detector put nothing: the refiner decides what holds.
std::vector<GraspRect> FootprintProposals(const TabletopSegmentation& seg, const TabletopObject& object,
                                          double margin_px, double max_width_px);

}  // namespace grasp::refine
