// The one-stage grasp detector: DarkNet-19 (width multiplier) with YOLO9000-style outputs on an S x S grid, the
// three angle heads of the paper's ablation, and the rotation ensemble module (REM) in the network's latter part.
//
// Per cell and anchor the final head predicts t_x, t_y, t_w, t_h, t_z (decoded as x = sigma(t_x) + c_x,
// w = p_w exp(t_w), z = sigma(t_z)) and the angle head's outputs:
//   Reg: 1 value (theta in [0, 180) degrees through a sigmoid);
//   Cls: 18 logits (10-degree bins);
//   Rot: 3 logits for the angle anchors 30, 90, 150 degrees plus 3 residuals (tanh, within +-30 degrees).
// With the REM, the last 3 x 3 convolution of DarkNet-19 is replaced by: a rotation convolution (5 x 5, turned by
// 0/45/90/135 degrees) with batch norm and leaky ReLU; an intermediate head (t_x, t_y, t_w, t_h, t_z and a
// four-way angle class over {0, 45, 90, 135} per anchor); rotation activation (the four responses weighted by that
// class's probabilities, the anchors' logits averaged); the intermediate output decompressed by a 1 x 1
// convolution and concatenated with the activated features before the final head. `rotation_activation = false`
// keeps the rotation convolution but averages its four responses (the ablation).
// Internal to detect_net (includes libtorch; not installed).
#pragma once

#include <string>

#include <torch/torch.h>

#include <grasp/detect/net/config.h>
#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/rotation_conv.h>

namespace grasp::net {

struct GraspNetOutput {
  torch::Tensor final;         // N x A x (5 + angle outputs) x S x S
  torch::Tensor intermediate;  // N x A x 9 x S x S (REM only; undefined otherwise)
};

class GraspNetImpl : public torch::nn::Module {
 public:
  explicit GraspNetImpl(const GraspNetConfig& cfg);
  GraspNetOutput forward(const torch::Tensor& x);
  const GraspNetConfig& config() const { return cfg_; }

 private:
  GraspNetConfig cfg_;
  torch::nn::Sequential trunk_;  // DarkNet-19 without its last 3 x 3 convolution
  ConvBnLeaky last_{nullptr};    // the plain last layer (no REM)
  RotationConv2d rot_{nullptr};
  torch::nn::BatchNorm2d rot_bn_{nullptr};
  torch::nn::Conv2d mid_head_{nullptr}, decompress_{nullptr}, head_{nullptr};
};
TORCH_MODULE(GraspNet);

}  // namespace grasp::net
