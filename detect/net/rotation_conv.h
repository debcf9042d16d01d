// The rotation convolution and rotation activation of the paper's rotation ensemble module (REM).
//
// RotationConv2d holds one learned base kernel per output channel (k x k, default 5 x 5) and, on every forward
// pass, rotates it by 0, 45, 90 and 135 degrees with bilinear interpolation: each rotated kernel is a fixed linear
// map of the base kernel, W_a = M_a W, where M_a (k^2 x k^2) samples the base kernel at the taps turned back by a
// (zero outside the k x k support). The four kernels are applied in one convolution, so gradients of all four reach
// the one base kernel through M_a. Output: N x 4 x C_out x H x W (the four orientations' responses).
//
// RotationActivation weights the four responses by the softmax of a four-way angle class (the intermediate head's
// prediction over {0, 45, 90, 135} degrees) and aggregates them as the paper does: sum_a p_a R_a / 4. Switching rotation activation off gives
// the plain mean of the four (the ablation "rotation convolution without rotation activation").
//
// Angles turn counter-clockwise as seen on screen (image y down), like the grasp angle.
// Internal to detect_net (includes libtorch; not installed).
#pragma once

#include <torch/torch.h>

namespace grasp::net {

// The k^2 x k^2 bilinear interpolation matrix that turns a k x k kernel by `degrees` counter-clockwise on screen.
torch::Tensor KernelRotationMatrix(int k, double degrees);

class RotationConv2dImpl : public torch::nn::Module {
 public:
  RotationConv2dImpl(int in_channels, int out_channels, int kernel = 5);
  // x: N x C_in x H x W -> N x 4 x C_out x H x W.
  torch::Tensor forward(const torch::Tensor& x);
  // The four rotated kernels, 4 x C_out x C_in x k x k (for tests and inspection).
  torch::Tensor RotatedKernels() const;
  torch::Tensor base_weight() const { return weight_; }
  int out_channels() const { return out_; }

 private:
  int in_, out_, k_;
  torch::Tensor weight_;     // C_out x C_in x k x k
  torch::Tensor bias_;       // C_out
  torch::Tensor rotations_;  // buffer: 4 x k^2 x k^2
  // Out of training the turned kernels are computed once and reused until the base kernel changes (its version
  // counter moves with every in-place update, an optimiser step or a load).
  torch::Tensor cached_;
  int64_t cached_version_ = -1;
};
TORCH_MODULE(RotationConv2d);

// responses: N x 4 x C x H x W; angle_logits: N x 4 x H x W (per cell) -> N x C x H x W.
torch::Tensor RotationActivation(const torch::Tensor& responses, const torch::Tensor& angle_logits);
// The ablation without rotation activation: the mean over the four orientations.
torch::Tensor RotationMean(const torch::Tensor& responses);

}  // namespace grasp::net
