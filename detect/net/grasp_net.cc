#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/net/distributed.h>

#include <algorithm>

namespace grasp::net {

double GraspNetGflop(const GraspNetConfig& cfg, int size) {
  cfg.Check();
  const auto& specs = DarkNet19Specs();
  double flop = 0;
  int c = 3, s = size;
  const auto conv = [&](int k, int cin, int cout, int hw) { flop += 2.0 * k * k * cin * cout * hw * hw; };
  for (size_t i = 0; i + 1 < specs.size(); ++i) {
    const int out = ScaledChannels(specs[i].channels, cfg.width);
    conv(specs[i].kernel, c, out, s);
    if (specs[i].pool_after) s /= 2;
    c = out;
  }
  const int A = cfg.anchors, out_final = A * (5 + AngleOutputs(cfg.angle_head));
  if (cfg.rem) {
    const int r = ScaledChannels(cfg.rem_channels, cfg.width), dec = std::max(8, r / 4);
    conv(5, c, 4 * r, s);    // the four turned kernels
    conv(1, r, A * 9, s);    // intermediate head
    conv(1, A * 9, dec, s);  // decompression
    conv(1, r + dec, out_final, s);
  } else {
    const int out = ScaledChannels(specs.back().channels, cfg.width);
    conv(specs.back().kernel, c, out, s);
    conv(1, out, out_final, s);
  }
  return flop / 1e9;
}

GraspNetImpl::GraspNetImpl(const GraspNetConfig& cfg) : cfg_(cfg) {
  cfg_.Check();
  const auto& specs = DarkNet19Specs();
  int c = 3;
  for (size_t i = 0; i + 1 < specs.size(); ++i) {
    const int out = ScaledChannels(specs[i].channels, cfg_.width);
    trunk_->push_back(ConvBnLeaky(c, out, specs[i].kernel));
    if (specs[i].pool_after) trunk_->push_back(torch::nn::MaxPool2d(torch::nn::MaxPool2dOptions(2).stride(2)));
    c = out;
  }
  register_module("trunk", trunk_);
  const int A = cfg_.anchors, out_final = A * (5 + AngleOutputs(cfg_.angle_head));
  int head_in = 0;
  if (cfg_.rem) {
    const int r = ScaledChannels(cfg_.rem_channels, cfg_.width);
    rot_ = register_module("rot", RotationConv2d(c, r, 5));
    rot_bn_ = register_module("rot_bn", torch::nn::BatchNorm2d(r));
    mid_head_ = register_module("mid_head", torch::nn::Conv2d(torch::nn::Conv2dOptions(r, A * 9, 1)));
    const int dec = std::max(8, r / 4);
    decompress_ = register_module("decompress", torch::nn::Conv2d(torch::nn::Conv2dOptions(A * 9, dec, 1)));
    head_in = r + dec;
  } else {
    const int out = ScaledChannels(specs.back().channels, cfg_.width);
    last_ = register_module("last", ConvBnLeaky(c, out, specs.back().kernel));
    head_in = out;
  }
  head_ = register_module("head", torch::nn::Conv2d(torch::nn::Conv2dOptions(head_in, out_final, 1)));
}

GraspNetOutput GraspNetImpl::forward(const torch::Tensor& x) {
  torch::Tensor f = trunk_->forward(x);
  GraspNetOutput out;
  const int A = cfg_.anchors;
  if (cfg_.rem) {
    const torch::Tensor responses = rot_->forward(f);  // N x 4 x R x S x S
    const auto sz = responses.sizes();
    // Batch norm and activation per orientation (shared statistics over the four).
    torch::Tensor r = responses.reshape({sz[0] * 4, sz[2], sz[3], sz[4]});
    r = torch::leaky_relu(BatchNorm(*rot_bn_, r), 0.1).reshape(sz);
    // The intermediate head reads the orientation-averaged features.
    const torch::Tensor mean = RotationMean(r);
    const torch::Tensor mid = mid_head_->forward(mean);  // N x A*9 x S x S
    out.intermediate = mid.reshape({sz[0], A, 9, sz[3], sz[4]});
    const torch::Tensor angle_logits = out.intermediate.slice(2, 5, 9).mean(1);  // N x 4 x S x S
    const torch::Tensor act = cfg_.rotation_activation ? RotationActivation(r, angle_logits) : mean;
    const torch::Tensor dec = torch::leaky_relu(decompress_->forward(mid), 0.1);
    f = torch::cat({act, dec}, 1);
  } else {
    f = last_->forward(f);
  }
  const torch::Tensor y = head_->forward(f);
  out.final = y.reshape({y.size(0), A, y.size(1) / A, y.size(2), y.size(3)});
  return out;
}

}  // namespace grasp::net
