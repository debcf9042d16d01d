#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/distributed.h>

#include <cmath>
#include <stdexcept>

namespace grasp::net {

const std::vector<ConvSpec>& DarkNet19Specs() {
  static const std::vector<ConvSpec> specs = {
      {3, 32, true},   {3, 64, true},    {3, 128, false}, {1, 64, false},   {3, 128, true},  {3, 256, false},
      {1, 128, false}, {3, 256, true},   {3, 512, false}, {1, 256, false},  {3, 512, false}, {1, 256, false},
      {3, 512, true},  {3, 1024, false}, {1, 512, false}, {3, 1024, false}, {1, 512, false}, {3, 1024, false}};
  return specs;
}

int ScaledChannels(int channels, double width) { return std::max(8, static_cast<int>(std::lround(channels * width))); }

ConvBnLeakyImpl::ConvBnLeakyImpl(int in, int out, int kernel) {
  conv_ = register_module("conv",
                          torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, kernel).padding(kernel / 2).bias(false)));
  bn_ = register_module("bn", torch::nn::BatchNorm2d(out));
}

torch::Tensor ConvBnLeakyImpl::forward(const torch::Tensor& x) {
  return torch::leaky_relu(BatchNorm(*bn_, conv_->forward(x)), 0.1);
}

DarkNet19Impl::DarkNet19Impl(double width, int in_channels) {
  if (!(width > 0 && width <= 4)) throw std::invalid_argument("DarkNet19: width multiplier must be in (0, 4]");
  int c = in_channels;
  for (const ConvSpec& s : DarkNet19Specs()) {
    const int out = ScaledChannels(s.channels, width);
    body_->push_back(ConvBnLeaky(c, out, s.kernel));
    if (s.pool_after) body_->push_back(torch::nn::MaxPool2d(torch::nn::MaxPool2dOptions(2).stride(2)));
    c = out;
  }
  out_channels_ = c;
  register_module("body", body_);
}

torch::Tensor DarkNet19Impl::forward(torch::Tensor x) { return body_->forward(x); }

torch::Tensor EncodedToTensor(const std::vector<cv::Mat>& encoded) {
  if (encoded.empty()) throw std::invalid_argument("EncodedToTensor: no image");
  const int H = encoded[0].rows, W = encoded[0].cols;
  torch::Tensor t = torch::empty({static_cast<long>(encoded.size()), 3, H, W}, torch::kFloat32);
  for (size_t i = 0; i < encoded.size(); ++i) {
    const cv::Mat& m = encoded[i];
    if (m.type() != CV_32FC3 || m.rows != H || m.cols != W)
      throw std::invalid_argument("EncodedToTensor: images must all be CV_32FC3 of one size");
    cv::Mat cont = m.isContinuous() ? m : m.clone();
    // HWC -> CHW
    torch::Tensor hwc = torch::from_blob(cont.data, {H, W, 3}, torch::kFloat32);
    t[static_cast<long>(i)] = hwc.permute({2, 0, 1});
  }
  return t;
}

}  // namespace grasp::net
