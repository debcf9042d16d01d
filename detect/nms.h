// Non-maximum suppression of rotated grasp rectangles (exact rotated IoU), for ranking a detector's candidates.
#pragma once

#include <vector>

#include <grasp/detect/grasp_rect.h>

namespace grasp {

struct NmsOptions {
  double iou_threshold = 0.3;         // a candidate overlapping a better one by more than this ...
  double angle_threshold_rad = 0.52;  // ... at an angle closer than this (30 degrees) is suppressed
  int max_keep = 100;
};

// Keeps candidates in descending score; a candidate is dropped when it overlaps an already kept one by more than
// iou_threshold with a closing angle within angle_threshold_rad (two grasps on one spot at very different angles
// are different grasps). Returns the kept candidates, best first; never empty when the input is not.
std::vector<GraspRect> RotatedNms(std::vector<GraspRect> candidates, const NmsOptions& opt = {});

}  // namespace grasp
