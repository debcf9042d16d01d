// Drawing grasp rectangles on images, in the style of the paper's figures: candidates in black, the best grasp with
// its opening edges (along the closing direction) in green and its plate edges (where the jaws sit) in red, and
// ground truth in thin blue.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/dataset.h>
#include <grasp/detect/metric.h>
#include <grasp/detect/predictions.h>

namespace grasp {

void DrawRect(cv::Mat& img, const Corners& c, const cv::Scalar& opening_color, const cv::Scalar& plate_color,
              int thickness);
// Ground truth (thin blue), candidates (black), and the first prediction (green/red) drawn on a copy of `bgr`.
cv::Mat DrawOverlay(const cv::Mat& bgr, const std::vector<LabelledGrasp>& truth, const std::vector<GraspRect>& preds,
                    bool mark_best = true);
// A colour visualisation of a depth map (holes black), for side-by-side figures.
cv::Mat ColorizeDepth(const cv::Mat& depth_m);

// `grasp draw`: for each sample of `ds` (only those in `ids` unless it is empty), DrawOverlay of its colour image,
// its positive rectangles and the first `max_candidates` of its predictions in `pred` (none when `pred` has no
// entry for it), written to out_dir/<id>_overlay.png. Returns how many were written; throws InputError naming an
// image that cannot be read, OutputError naming a file that cannot be written.
int WriteOverlays(const Dataset& ds, const Predictions& pred, const std::filesystem::path& out_dir,
                  const std::vector<std::string>& ids, int max_candidates);

}  // namespace grasp
