// DarkNet-19 (YOLO9000's backbone) in libtorch, with a width multiplier so a compact variant runs on two CPU cores.
// Only this folder includes libtorch headers.
//
// Layers (channels at width 1.0; every conv is conv + batch norm + leaky ReLU 0.1, 3x3 convs padded by 1):
//   3x3 32, max 2 | 3x3 64, max 2 | 3x3 128, 1x1 64, 3x3 128, max 2 | 3x3 256, 1x1 128, 3x3 256, max 2 |
//   3x3 512, 1x1 256, 3x3 512, 1x1 256, 3x3 512, max 2 | 3x3 1024, 1x1 512, 3x3 1024, 1x1 512, 3x3 1024
// Output stride 32: a 320x320 input gives a 10x10 grid. (The 19th layer, the classifier, is replaced by the grasp
// head in the detector.)
// Internal to detect_net (includes libtorch; not installed).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <torch/torch.h>

namespace grasp::net {

struct ConvSpec {
  int kernel;    // 1 or 3
  int channels;  // at width 1.0
  bool pool_after;
};
// The 18 convolutions of DarkNet-19 in order.
const std::vector<ConvSpec>& DarkNet19Specs();
// Channels of a layer at a width multiplier (rounded, at least 8).
int ScaledChannels(int channels, double width);

class ConvBnLeakyImpl : public torch::nn::Module {
 public:
  ConvBnLeakyImpl(int in, int out, int kernel);
  torch::Tensor forward(const torch::Tensor& x);

 private:
  torch::nn::Conv2d conv_{nullptr};
  torch::nn::BatchNorm2d bn_{nullptr};
};
TORCH_MODULE(ConvBnLeaky);

class DarkNet19Impl : public torch::nn::Module {
 public:
  // `width` scales every layer's channels; `in_channels` is 3 (R, G, D).
  explicit DarkNet19Impl(double width = 1.0, int in_channels = 3);
  torch::Tensor forward(torch::Tensor x);
  int out_channels() const { return out_channels_; }

 private:
  torch::nn::Sequential body_;
  int out_channels_ = 0;
};
TORCH_MODULE(DarkNet19);

// Stacks encoded images (CV_32FC3 from EncodeRgbd, all the same size) into an N x 3 x H x W float tensor.
torch::Tensor EncodedToTensor(const std::vector<cv::Mat>& encoded);

}  // namespace grasp::net
