// The detector's decoding (network output -> grasp rectangles) and its training loss (the paper's Sec. III-D).
//
// Output layout (grasp_net.h): final N x A x (5 + D) x S x S with channels t_x, t_y, t_w, t_h, t_z, angle...;
// intermediate (REM) N x A x 9 x S x S with t_x, t_y, t_w, t_h, t_z and four angle logits over {0, 45, 90, 135}.
// Decoding, in grid-cell units (multiply by the stride for input pixels):
//   x = sigmoid(t_x) + c_x,  y = sigmoid(t_y) + c_y,  w = p_w exp(t_w),  h = p_h exp(t_h),  z = sigmoid(t_z),
//   theta: Reg pi * sigmoid(t);  Cls the argmax of 18 bins times 10 degrees;  Rot anchor (30/90/150 degrees) of the
//   argmax plus 30 degrees * tanh(its residual).  w is the opening (along theta), h the jaw size.
//
// Loss, per image of the batch and summed over cells (divided by the batch size):
//   L = lcd [sum m ((x - xg)^2 + (y - yg)^2) + sum m ((w - wg)^2 + (h - hg)^2)]
//     + lpr [sum m (z - zg)^2] + lnoobj [sum (1 - m)(1 - ignore) z^2]
//     + lag AngLoss(theta, thetag; m)
//     + the same coordinate and confidence terms for the intermediate output at half weight
//     + lag / 2 CE(four-way class of thetag, intermediate angle logits; m)
// with lcd = lag = 1, lpr = 5 (the paper), m = 1 on the cell and anchor a ground truth is assigned to, and
// zg = IoU(predicted, ground-truth rectangle) (the paper's z^g, exact rotated IoU, held constant in the gradient).
// The paper writes l2 norms; as YOLO9000 does we use squared errors. Where the paper is silent we follow YOLO9000:
//   - a ground truth goes to the cell holding its centre and to the anchor whose shape (p_w, p_h) overlaps its
//     (w, h) best, both centred and axis-aligned; when two fall on one cell and anchor the later wins;
//   - cells without a ground truth push z towards 0 with lnoobj = 1 (YOLO9000's noobject_scale), except where the
//     prediction already overlaps some ground truth by more than `ignore_iou` = 0.6 (YOLO9000's thresh); the
//     intermediate head gets the same at half weight.
// AngLoss: Cls cross entropy over the 18 bins (target round(thetag / 10 deg) mod 18); Reg the squared angle error
// wrapped to (-90, 90] degrees, in radians; Rot cross entropy over the three angle anchors (the anchor whose
// 60-degree sector holds thetag) plus the squared residual error of that anchor, in radians.
// Internal to detect_net (includes libtorch; not installed); LossWeights is in config.h.
#pragma once

#include <vector>

#include <torch/torch.h>

#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/net/grasp_net.h>

namespace grasp::net {

// Anchor shapes (p_w, p_h) in grid cells: one (1.99, 1.99) or the paper's seven.
std::vector<std::pair<double, double>> AnchorShapes(int anchors);

struct LossParts {
  torch::Tensor total;                                                           // scalar, differentiable
  double coord = 0, confidence = 0, no_object = 0, angle = 0, intermediate = 0;  // values, for logs
  int assigned = 0;                                                              // ground truths assigned to a cell
};

// `truth[n]`: image n's positive rectangles in input pixels. `stride`: input pixels per grid cell.
LossParts GraspLoss(const GraspNetOutput& out, const std::vector<std::vector<GraspRect>>& truth,
                    const GraspNetConfig& cfg, double stride, const LossWeights& w = {});

// All S x S x A predictions of image `n` as rectangles in input pixels, scored by z (unsorted).
std::vector<GraspRect> DecodeGrasps(const GraspNetOutput& out, int n, const GraspNetConfig& cfg, double stride);

}  // namespace grasp::net
