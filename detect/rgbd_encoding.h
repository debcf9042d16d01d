// The detector's input encoding, torch-free so it is tested and shared without libtorch.
//
// As in the paper, the network sees R, G and depth (the blue channel replaced by depth). Channels are float32:
//   R, G: the 8-bit values divided by 255, in [0, 1];
//   D:    0.5 + (m - d) / (2 * depth_span_m), clipped to [0, 1], where d is the depth in metres and m the median of
//         the image's valid depth (about the table's distance). So the table sits near 0.5 and a point depth_span_m
//         (default 0.10 m) nearer than the median reaches 1. Holes (d = 0) get 0.5, the table's value. The median is
//         per image, so the encoding is invariant to the camera's height and the same for z-depth and range images
//         up to their slight difference in shape.
#pragma once

#include <opencv2/core.hpp>

namespace grasp {

struct RgbdEncodingOptions {
  double depth_span_m = 0.10;
};

// bgr: CV_8UC3, depth_m: CV_32F of the same size. Returns CV_32FC3 with channels (R, G, D) in that order.
cv::Mat EncodeRgbd(const cv::Mat& bgr, const cv::Mat& depth_m, const RgbdEncodingOptions& opt = {});
// The median of the positive values (0 when none).
double MedianValidDepth(const cv::Mat& depth_m);

}  // namespace grasp
