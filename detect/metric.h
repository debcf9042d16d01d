// The Cornell rectangle metric.
//
// A predicted rectangle is correct when, for some ground-truth rectangle, (1) the angle difference modulo 180
// degrees is below 30 degrees and (2) the IoU exceeds the threshold tau (strictly). The IoU is taken against the
// labelled corner polygon as drawn (not a refitted 5-D rectangle), and the ground-truth angle is that of its first
// edge, the closing direction.
#pragma once

#include <vector>

#include <grasp/core/math.h>
#include <grasp/detect/grasp_rect.h>

namespace grasp {

struct LabelledGrasp {
  GraspRect rect;   // 5-D form of the corners (FromCorners)
  Corners corners;  // as labelled
  int line = 0;     // first line of the rectangle in its label file (0 when generated)
};

LabelledGrasp MakeLabelled(const Corners& corners, int line = 0);
LabelledGrasp MakeLabelled(const GraspRect& rect);

struct MetricOptions {
  double iou_threshold = 0.25;
  double max_angle_diff_rad = 30.0 * kPi / 180.0;
};

// True when `pred` matches some rectangle in `truth` under the Cornell metric.
bool IsCorrectGrasp(const GraspRect& pred, const std::vector<LabelledGrasp>& truth, const MetricOptions& opt);
// The best IoU over truth rectangles whose angle is within the tolerance (0 when none is).
double BestMatchingIoU(const GraspRect& pred, const std::vector<LabelledGrasp>& truth, const MetricOptions& opt);

}  // namespace grasp
