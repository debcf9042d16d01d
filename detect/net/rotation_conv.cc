#include <grasp/detect/net/rotation_conv.h>

#include <cmath>
#include <stdexcept>

#include <grasp/core/math.h>

namespace grasp::net {

torch::Tensor KernelRotationMatrix(int k, double degrees) {
  if (k < 1 || k % 2 == 0) throw std::invalid_argument("KernelRotationMatrix: the kernel size must be odd");
  const int n = k * k;
  torch::Tensor m = torch::zeros({n, n}, torch::kFloat64);
  auto a = m.accessor<double, 2>();
  const double c = (k - 1) / 2.0, t = degrees * kPi / 180;
  // Screen coordinates: column x to the right, row y down; a counter-clockwise turn on screen by t maps
  // (x, y) -> (x cos t + y sin t, -x sin t + y cos t). The rotated kernel's tap (x, y) takes the base kernel at the
  // inverse turn of (x, y).
  const double ct = std::cos(t), st = std::sin(t);
  for (int r = 0; r < k; ++r)
    for (int col = 0; col < k; ++col) {
      const double x = col - c, y = r - c;
      const double bx = x * ct - y * st + c, by = x * st + y * ct + c;  // inverse turn
      const int x0 = static_cast<int>(std::floor(bx + 1e-9)), y0 = static_cast<int>(std::floor(by + 1e-9));
      const double fx = bx - x0, fy = by - y0;
      for (int dy = 0; dy <= 1; ++dy)
        for (int dx = 0; dx <= 1; ++dx) {
          const int xx = x0 + dx, yy = y0 + dy;
          const double w = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
          if (w < 1e-12 || xx < 0 || yy < 0 || xx >= k || yy >= k) continue;
          a[r * k + col][yy * k + xx] += w;
        }
    }
  return m.to(torch::kFloat32);
}

RotationConv2dImpl::RotationConv2dImpl(int in_channels, int out_channels, int kernel)
    : in_(in_channels), out_(out_channels), k_(kernel) {
  if (in_channels < 1 || out_channels < 1) throw std::invalid_argument("RotationConv2d: channels must be positive");
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_channels * kernel * kernel));
  weight_ = register_parameter("weight", torch::empty({out_, in_, k_, k_}).uniform_(-bound, bound));
  bias_ = register_parameter("bias", torch::zeros({out_}));
  std::vector<torch::Tensor> mats;
  for (double deg : {0.0, 45.0, 90.0, 135.0}) mats.push_back(KernelRotationMatrix(k_, deg));
  rotations_ = register_buffer("rotations", torch::stack(mats));
}

torch::Tensor RotationConv2dImpl::RotatedKernels() const {
  // W_a = M_a vec(W) for every (out, in) pair: (O*I) x k^2 times (k^2 x k^2)^T per angle.
  const torch::Tensor flat = weight_.reshape({out_ * in_, k_ * k_});
  const torch::Tensor rot = torch::einsum("aij,pj->api", {rotations_, flat});  // 4 x (O*I) x k^2
  return rot.reshape({4, out_, in_, k_, k_});
}

torch::Tensor RotationConv2dImpl::forward(const torch::Tensor& x) {
  torch::Tensor w;
  if (is_training() || torch::GradMode::is_enabled()) {
    w = RotatedKernels().reshape({4 * out_, in_, k_, k_});
  } else {
    const int64_t version = weight_._version();
    if (!cached_.defined() || cached_version_ != version) {
      cached_ = RotatedKernels().reshape({4 * out_, in_, k_, k_}).detach();
      cached_version_ = version;
    }
    w = cached_;
  }
  const torch::Tensor b = bias_.repeat({4});
  const torch::Tensor y = torch::conv2d(x, w, b, /*stride=*/1, /*padding=*/k_ / 2);
  return y.reshape({x.size(0), 4, out_, y.size(2), y.size(3)});
}

torch::Tensor RotationActivation(const torch::Tensor& responses, const torch::Tensor& angle_logits) {
  const torch::Tensor p = torch::softmax(angle_logits, 1).unsqueeze(2);  // N x 4 x 1 x H x W
  return (responses * p).sum(1) / 4.0;  // the paper's d_l = sum_i d_l^i (.) theta_m^i / 4
}

torch::Tensor RotationMean(const torch::Tensor& responses) { return responses.mean(1); }

}  // namespace grasp::net
