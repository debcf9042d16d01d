// Drawing grasp rectangles on images, in the style of the paper's figures: candidates in black, the best grasp with
// its opening edges (along the closing direction) in green and its plate edges (where the jaws sit) in red, and
// ground truth in thin blue.
#pragma once

#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/metric.h>

namespace grasp {

void DrawRect(cv::Mat& img, const Corners& c, const cv::Scalar& opening_color, const cv::Scalar& plate_color,
              int thickness);
// Ground truth (thin blue), candidates (black), and the first prediction (green/red) drawn on a copy of `bgr`.
cv::Mat DrawOverlay(const cv::Mat& bgr, const std::vector<LabelledGrasp>& truth, const std::vector<GraspRect>& preds,
                    bool mark_best = true);
// A colour visualisation of a depth map (holes black), for side-by-side figures.
cv::Mat ColorizeDepth(const cv::Mat& depth_m);

}  // namespace grasp
