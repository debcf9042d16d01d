#include <grasp/detect/net/rotation_conv.h>

#include <gtest/gtest.h>

#include <grasp/core/math.h>

namespace grasp::net {
namespace {

// A quarter turn counter-clockwise on screen of the last two dims (rows y down, columns x right).
torch::Tensor Rot90(const torch::Tensor& t) { return torch::rot90(t, 1, {-2, -1}); }

TEST(RotationConv, QuarterTurnOfTheInputTurnsAndPermutesTheOutput) {
  torch::manual_seed(3);
  RotationConv2d rc(3, 6, 5);
  const torch::Tensor x = torch::randn({2, 3, 17, 17});
  torch::NoGradGuard ng;
  const torch::Tensor y = rc->forward(x), yr = rc->forward(Rot90(x));
  // Turning the input by 90 degrees: the 90-degree branch sees what the 0-degree branch saw, turned; the
  // 135-degree branch what the 45-degree branch saw. The kernels at 0 and 90 are exact permutations of the base.
  EXPECT_LT((yr.select(1, 2) - Rot90(y.select(1, 0))).abs().max().item<float>(), 1e-5);
  EXPECT_LT((yr.select(1, 3) - Rot90(y.select(1, 1))).abs().max().item<float>(), 1e-5);
}

TEST(RotationConv, KernelTurnsAreExactAtRightAnglesAndCloseAtFortyFive) {
  const torch::Tensor w = torch::randn({1, 1, 5, 5});
  const torch::Tensor m90 = KernelRotationMatrix(5, 90), m45 = KernelRotationMatrix(5, 45);
  const torch::Tensor w90 = torch::matmul(m90, w.reshape({25})).reshape({5, 5});
  EXPECT_LT((w90 - Rot90(w.reshape({5, 5}))).abs().max().item<float>(), 1e-6);
  // Two 45-degree turns make a quarter turn only up to bilinear smoothing and the corners lost outside the 5 x 5
  // support: at the centre tap and on the axes it is exact; overall the error is bounded by the kernel's size.
  const torch::Tensor w45x2 = torch::matmul(m45, torch::matmul(m45, w.reshape({25}))).reshape({5, 5});
  EXPECT_NEAR(w45x2[2][2].item<float>(), w90[2][2].item<float>(), 1e-6);
  // A smooth kernel (a Gaussian bump, sigma 1 tap across and 2 along) turned by 45 degrees: bilinear interpolation
  // errs by at most (h^2 / 8)(max |f_xx| + max |f_yy|) with h = 1 tap, here (1 + 0.25) / 8 = 0.16 of the peak; the
  // stated tolerance is 0.1 of the peak (the worst tap measured 0.07).
  torch::Tensor g = torch::zeros({5, 5});
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 5; ++c) g[r][c] = std::exp(-((r - 2.0) * (r - 2.0) + 0.25 * (c - 2.0) * (c - 2.0)) / 2.0);
  const torch::Tensor g45 = torch::matmul(m45, g.reshape({25})).reshape({5, 5});
  // Compared where the turned tap still falls inside the base kernel's 5 x 5 support (the square turned by 45
  // degrees pokes out of itself at the corners, where there is no base kernel to sample).
  const double t = kPi / 4;
  int compared = 0;
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 5; ++c) {
      const double x = c - 2.0, y = r - 2.0;
      const double bx = x * std::cos(t) - y * std::sin(t), by = x * std::sin(t) + y * std::cos(t);
      if (std::fabs(bx) > 2 || std::fabs(by) > 2) continue;
      EXPECT_NEAR(g45[r][c].item<float>(), std::exp(-(by * by + 0.25 * bx * bx) / 2.0), 0.1) << r << "," << c;
      ++compared;
    }
  EXPECT_EQ(compared, 13);  // the taps within 2 of the centre in the turned frame
}

TEST(RotationConv, CachedKernelsFollowTheBaseKernel) {
  RotationConv2d rc(2, 3, 5);
  rc->eval();
  torch::NoGradGuard ng;
  const torch::Tensor x = torch::randn({1, 2, 9, 9});
  const torch::Tensor a = rc->forward(x);
  EXPECT_TRUE(torch::equal(a, rc->forward(x)));  // the cache gives the same answer
  rc->base_weight().mul_(2.0);                   // an in-place change, as an optimiser step or a load makes
  const torch::Tensor b = rc->forward(x);
  // Doubling the kernel doubles the response less the bias (zero here): the cache was refreshed.
  EXPECT_LT((b - 2 * a).abs().max().item<float>(), 1e-5);
}

TEST(RotationConv, GradientsReachTheBaseKernel) {
  RotationConv2d rc(2, 3, 5);
  const torch::Tensor x = torch::randn({1, 2, 9, 9});
  const torch::Tensor y = rc->forward(x);
  // Only the 45-degree branch contributes to the loss: its gradient must still arrive at the base kernel.
  y.select(1, 1).pow(2).sum().backward();
  const torch::Tensor g = rc->base_weight().grad();
  ASSERT_TRUE(g.defined());
  EXPECT_GT(g.abs().sum().item<float>(), 0.0f);
}

TEST(RotationConv, ActivationWeightsTheOrientations) {
  const torch::Tensor r = torch::arange(4, torch::kFloat32).reshape({1, 4, 1, 1, 1}).expand({1, 4, 2, 3, 3}).clone();
  torch::Tensor logits = torch::zeros({1, 4, 3, 3});
  logits.select(1, 2).fill_(50.0);                                                  // certain: 90 degrees
  EXPECT_NEAR(RotationActivation(r, logits).mean().item<float>(), 2.0f / 4, 1e-4);  // p = (0, 0, 1, 0), / 4
  EXPECT_NEAR(RotationMean(r).mean().item<float>(), 1.5f, 1e-6);
}

}  // namespace
}  // namespace grasp::net
