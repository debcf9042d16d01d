#include <grasp/detect/net/darknet.h>

#include <gtest/gtest.h>

#include <grasp/detect/rgbd_encoding.h>

namespace grasp::net {
namespace {

// Parameters of the conv + batch-norm stack, counted by hand from the layer table.
int64_t ExpectedParameters(double width) {
  int64_t n = 0;
  int c = 3;
  for (const ConvSpec& s : DarkNet19Specs()) {
    const int out = ScaledChannels(s.channels, width);
    n += static_cast<int64_t>(s.kernel) * s.kernel * c * out + 2 * out;  // weights (no bias) + BN gamma, beta
    c = out;
  }
  return n;
}

TEST(DarkNet19, LayoutAndStride) {
  EXPECT_EQ(DarkNet19Specs().size(), 18u);
  torch::NoGradGuard ng;
  DarkNet19 net(0.25);
  net->eval();
  const torch::Tensor y = net->forward(torch::rand({2, 3, 320, 320}));
  EXPECT_EQ(y.sizes(), (std::vector<int64_t>{2, 256, 10, 10}));
  int64_t params = 0;
  for (const auto& p : net->parameters()) params += p.numel();
  EXPECT_EQ(params, ExpectedParameters(0.25));
  // Full width: 19.8 M parameters (DarkNet-19 without its 1x1 classifier).
  // With the 1x1 classifier (1024 x 1000 + 1000) this is DarkNet-19's published 20.8 M.
  EXPECT_EQ(ExpectedParameters(1.0), 19'817'376);
}

TEST(DarkNet19, EncodedImagesBecomeChannelsFirst) {
  cv::Mat bgr(2, 3, CV_8UC3, cv::Scalar(0, 51, 255));
  cv::Mat d(2, 3, CV_32F, cv::Scalar(0.5f));
  d.at<float>(1, 2) = 0.45f;
  const cv::Mat e = grasp::EncodeRgbd(bgr, d);
  const torch::Tensor t = EncodedToTensor({e, e});
  ASSERT_EQ(t.sizes(), (std::vector<int64_t>{2, 3, 2, 3}));
  EXPECT_FLOAT_EQ(t[1][0][0][0].item<float>(), 1.0f);     // R
  EXPECT_FLOAT_EQ(t[1][1][0][0].item<float>(), 0.2f);     // G = 51/255
  EXPECT_NEAR(t[0][2][1][2].item<float>(), 0.75f, 1e-6);  // D
  EXPECT_THROW(EncodedToTensor({}), std::invalid_argument);
}

}  // namespace
}  // namespace grasp::net
