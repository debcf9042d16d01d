#include <grasp/core/math.h>
#include <grasp/detect/net/grasp_loss.h>

#include <cmath>
#include <limits>

#include <grasp/detect/polygon.h>

namespace grasp::net {

namespace {

constexpr double kMaxLogScale = 4.0;  // t_w, t_h clamped before exp, so one bad step cannot overflow

// The angle of each prediction from its angle-head channels, in radians; `a` is A x D x S x S (one image).
torch::Tensor DecodeAngle(const torch::Tensor& a, AngleHead head) {
  if (head == AngleHead::kReg) return kPi * torch::sigmoid(a.select(1, 0));
  if (head == AngleHead::kCls) return a.argmax(1).to(torch::kFloat32) * (10 * kDeg);
  const torch::Tensor k = a.slice(1, 0, 3).argmax(1, /*keepdim=*/true);  // A x 1 x S x S
  const torch::Tensor res = a.slice(1, 3, 6).gather(1, k).squeeze(1);
  return (30 * kDeg + 60 * kDeg * k.squeeze(1).to(torch::kFloat32)) + 30 * kDeg * torch::tanh(res);
}

// Decoded (x, y, w, h, z, theta) of every prediction of one image: each A x S x S, grid units, detached, CPU.
struct Decoded {
  torch::Tensor x, y, w, h, z, theta;
};
Decoded DecodeImage(const torch::Tensor& o, const std::vector<std::pair<double, double>>& anchors, bool intermediate,
                    AngleHead head) {
  const int64_t A = o.size(0), S_y = o.size(2), S_x = o.size(3);
  const torch::Tensor t = o.detach().to(torch::kCPU).to(torch::kFloat32);
  const torch::Tensor cx = torch::arange(S_x, torch::kFloat32).view({1, 1, S_x});
  const torch::Tensor cy = torch::arange(S_y, torch::kFloat32).view({1, S_y, 1});
  torch::Tensor pw = torch::empty({A, 1, 1}), ph = torch::empty({A, 1, 1});
  for (int64_t a = 0; a < A; ++a) pw[a] = anchors[a].first, ph[a] = anchors[a].second;
  Decoded d;
  d.x = torch::sigmoid(t.select(1, 0)) + cx;
  d.y = torch::sigmoid(t.select(1, 1)) + cy;
  d.w = pw * torch::exp(t.select(1, 2).clamp(-kMaxLogScale, kMaxLogScale));
  d.h = ph * torch::exp(t.select(1, 3).clamp(-kMaxLogScale, kMaxLogScale));
  d.z = torch::sigmoid(t.select(1, 4));
  d.theta = intermediate ? t.slice(1, 5, 9).argmax(1).to(torch::kFloat32) * (45 * kDeg)
                         : DecodeAngle(t.slice(1, 5, t.size(1)), head);
  return d;
}

GraspRect RectAt(const Decoded& d, int64_t a, int64_t j, int64_t i, double stride) {
  GraspRect r;
  r.x = d.x[a][j][i].item<float>() * stride;
  r.y = d.y[a][j][i].item<float>() * stride;
  r.w = d.w[a][j][i].item<float>() * stride;
  r.h = d.h[a][j][i].item<float>() * stride;
  r.theta = WrapAngle(d.theta[a][j][i].item<float>());
  r.score = d.z[a][j][i].item<float>();
  return r;
}

// Shape-only IoU of two centred axis-aligned boxes (YOLO9000's anchor assignment).
double ShapeIoU(double w0, double h0, double w1, double h1) {
  const double inter = std::min(w0, w1) * std::min(h0, h1);
  return inter / (w0 * h0 + w1 * h1 - inter);
}

// Squared grasp-angle error wrapped to (-pi/2, pi/2].
torch::Tensor WrappedSq(const torch::Tensor& a, const torch::Tensor& b) {
  torch::Tensor d = a - b;
  d = d - kPi * torch::round(d / kPi);
  return d * d;
}

struct Assignment {
  int64_t n, a, j, i;
  GraspRect truth;  // grid units for x, y, w, h; theta in [0, pi)
};

// Confidence targets and the no-object mask for one head. Returns (zg per assignment, noobj mask N x A x S x S).
std::pair<torch::Tensor, torch::Tensor> ConfidenceTargets(const torch::Tensor& out, const std::vector<Assignment>& as,
                                                          const std::vector<std::vector<GraspRect>>& truth,
                                                          const std::vector<std::pair<double, double>>& anchors,
                                                          bool intermediate, AngleHead head, double stride,
                                                          double ignore_iou) {
  const int64_t N = out.size(0), A = out.size(1), S_y = out.size(3), S_x = out.size(4);
  torch::Tensor noobj = torch::ones({N, A, S_y, S_x});
  auto nm = noobj.accessor<float, 4>();
  std::vector<Decoded> dec;
  for (int64_t n = 0; n < N; ++n) dec.push_back(DecodeImage(out[n], anchors, intermediate, head));
  for (int64_t n = 0; n < N; ++n) {
    if (truth[n].empty()) continue;
    const Decoded& d = dec[n];
    auto x = d.x.accessor<float, 3>(), y = d.y.accessor<float, 3>(), w = d.w.accessor<float, 3>(),
         h = d.h.accessor<float, 3>(), th = d.theta.accessor<float, 3>();
    for (int64_t a = 0; a < A; ++a)
      for (int64_t j = 0; j < S_y; ++j)
        for (int64_t i = 0; i < S_x; ++i) {
          GraspRect p;
          p.x = x[a][j][i] * stride, p.y = y[a][j][i] * stride, p.w = w[a][j][i] * stride;
          p.h = h[a][j][i] * stride, p.theta = WrapAngle(th[a][j][i]);
          const double rp = 0.5 * std::hypot(p.w, p.h);
          for (const GraspRect& g : truth[n]) {
            if (std::hypot(p.x - g.x, p.y - g.y) > rp + 0.5 * std::hypot(g.w, g.h)) continue;
            if (RectIoU(p, g) > ignore_iou) {
              nm[n][a][j][i] = 0;
              break;
            }
          }
        }
  }
  torch::Tensor zg = torch::zeros({static_cast<int64_t>(as.size())});
  for (size_t k = 0; k < as.size(); ++k) {
    const Assignment& s = as[k];
    GraspRect g = s.truth;
    g.x *= stride, g.y *= stride, g.w *= stride, g.h *= stride;
    zg[k] = RectIoU(RectAt(dec[s.n], s.a, s.j, s.i, stride), g);
    nm[s.n][s.a][s.j][s.i] = 0;
  }
  return {zg, noobj};
}

}  // namespace

std::vector<std::pair<double, double>> AnchorShapes(int anchors) {
  if (anchors == 1) return {{1.99, 1.99}};
  return {{0.76, 1.99}, {0.76, 3.2}, {1.99, 0.76}, {1.99, 1.99}, {1.99, 3.2}, {3.2, 3.2}, {3.2, 0.76}};
}

LossParts GraspLoss(const GraspNetOutput& out, const std::vector<std::vector<GraspRect>>& truth,
                    const GraspNetConfig& cfg, double stride, const LossWeights& wt) {
  const torch::Tensor& f = out.final;
  const int64_t N = f.size(0), A = f.size(1), S_y = f.size(3), S_x = f.size(4);
  if (static_cast<int64_t>(truth.size()) != N) throw std::invalid_argument("GraspLoss: one truth list per image");
  const auto anchors = AnchorShapes(cfg.anchors);

  // Assign each ground truth to its cell and best anchor; the later one wins a shared slot.
  std::vector<Assignment> as;
  {
    std::vector<int64_t> slot(N * A * S_y * S_x, -1);
    for (int64_t n = 0; n < N; ++n)
      for (const GraspRect& g : truth[n]) {
        const double gx = g.x / stride, gy = g.y / stride;
        const int64_t i = static_cast<int64_t>(std::floor(gx)), j = static_cast<int64_t>(std::floor(gy));
        if (i < 0 || j < 0 || i >= S_x || j >= S_y) continue;
        int64_t best = 0;
        double best_iou = -1;
        for (int64_t a = 0; a < A; ++a) {
          const double v = ShapeIoU(g.w / stride, g.h / stride, anchors[a].first, anchors[a].second);
          if (v > best_iou) best_iou = v, best = a;
        }
        GraspRect t = g;
        t.x = gx, t.y = gy, t.w = g.w / stride, t.h = g.h / stride, t.theta = WrapAngle(g.theta);
        int64_t& s = slot[((n * A + best) * S_y + j) * S_x + i];
        if (s >= 0) {
          as[s].truth = t;
        } else {
          s = static_cast<int64_t>(as.size());
          as.push_back({n, best, j, i, t});
        }
      }
  }
  LossParts parts;
  parts.assigned = static_cast<int>(as.size());
  const int64_t M = static_cast<int64_t>(as.size());
  torch::Tensor idx_n = torch::empty({M}, torch::kLong), idx_a = torch::empty({M}, torch::kLong),
                idx_j = torch::empty({M}, torch::kLong), idx_i = torch::empty({M}, torch::kLong);
  torch::Tensor gx = torch::empty({M}), gy = torch::empty({M}), gw = torch::empty({M}), gh = torch::empty({M}),
                gth = torch::empty({M}), cx = torch::empty({M}), cy = torch::empty({M}), pw = torch::empty({M}),
                ph = torch::empty({M});
  for (int64_t k = 0; k < M; ++k) {
    const Assignment& s = as[k];
    idx_n[k] = s.n, idx_a[k] = s.a, idx_j[k] = s.j, idx_i[k] = s.i;
    gx[k] = s.truth.x, gy[k] = s.truth.y, gw[k] = s.truth.w, gh[k] = s.truth.h, gth[k] = s.truth.theta;
    cx[k] = static_cast<double>(s.i), cy[k] = static_cast<double>(s.j);
    pw[k] = anchors[s.a].first, ph[k] = anchors[s.a].second;
  }
  const double inv_n = 1.0 / N;

  // Coordinate, confidence and no-object terms of one head; returns (coord, conf, noobj) sums.
  const auto box_terms = [&](const torch::Tensor& o, bool intermediate) {
    // o: N x A x C x S x S -> the assigned cells' channels, M x C.
    const torch::Tensor sel = o.permute({0, 1, 3, 4, 2}).index({idx_n, idx_a, idx_j, idx_i});
    const torch::Tensor x = torch::sigmoid(sel.select(1, 0)) + cx, y = torch::sigmoid(sel.select(1, 1)) + cy;
    const torch::Tensor w = pw * torch::exp(sel.select(1, 2).clamp(-kMaxLogScale, kMaxLogScale));
    const torch::Tensor h = ph * torch::exp(sel.select(1, 3).clamp(-kMaxLogScale, kMaxLogScale));
    const torch::Tensor z = torch::sigmoid(sel.select(1, 4));
    const auto [zg, noobj] =
        ConfidenceTargets(o, as, truth, anchors, intermediate, cfg.angle_head, stride, wt.ignore_iou);
    const torch::Tensor zall = torch::sigmoid(o.select(2, 4));
    torch::Tensor coord = ((x - gx).pow(2) + (y - gy).pow(2) + (w - gw).pow(2) + (h - gh).pow(2)).sum();
    torch::Tensor conf = (z - zg).pow(2).sum();
    torch::Tensor nobj = (noobj * zall.pow(2)).sum();
    return std::make_tuple(coord, conf, nobj, sel);
  };

  const auto [coord, conf, nobj, sel] = box_terms(f, false);
  torch::Tensor angle;
  const torch::Tensor ang = sel.slice(1, 5, sel.size(1));
  if (M == 0) {
    angle = f.sum() * 0;
  } else if (cfg.angle_head == AngleHead::kCls) {
    const torch::Tensor bin = torch::remainder(torch::round(gth / (10 * kDeg)), 18).to(torch::kLong);
    angle = torch::nn::functional::cross_entropy(
        ang, bin, torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kSum));
  } else if (cfg.angle_head == AngleHead::kReg) {
    angle = WrappedSq(kPi * torch::sigmoid(ang.select(1, 0)), gth).sum();
  } else {
    const torch::Tensor k = torch::clamp(torch::floor(gth / (60 * kDeg)), 0, 2).to(torch::kLong);
    const torch::Tensor residual = gth - (30 * kDeg + 60 * kDeg * k.to(torch::kFloat32));
    const torch::Tensor pred = 30 * kDeg * torch::tanh(ang.slice(1, 3, 6).gather(1, k.unsqueeze(1)).squeeze(1));
    angle = torch::nn::functional::cross_entropy(
                ang.slice(1, 0, 3), k, torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kSum)) +
            (pred - residual).pow(2).sum();
  }
  torch::Tensor total = wt.coord * coord + wt.confidence * conf + wt.no_object * nobj + wt.angle * angle;
  parts.coord = coord.item<double>() * inv_n;
  parts.confidence = conf.item<double>() * inv_n;
  parts.no_object = nobj.item<double>() * inv_n;
  parts.angle = angle.item<double>() * inv_n;
  if (out.intermediate.defined()) {
    const auto [mcoord, mconf, mnobj, msel] = box_terms(out.intermediate, true);
    torch::Tensor mang = msel.sum() * 0;
    if (M > 0) {
      const torch::Tensor cls4 = torch::remainder(torch::round(gth / (45 * kDeg)), 4).to(torch::kLong);
      mang = torch::nn::functional::cross_entropy(
          msel.slice(1, 5, 9), cls4, torch::nn::functional::CrossEntropyFuncOptions().reduction(torch::kSum));
    }
    const torch::Tensor mid = wt.coord * mcoord + wt.confidence * mconf + wt.no_object * mnobj + wt.angle * mang;
    total = total + wt.intermediate * mid;
    parts.intermediate = wt.intermediate * mid.item<double>() * inv_n;
  }
  parts.total = total * inv_n;
  return parts;
}

std::vector<GraspRect> DecodeGrasps(const GraspNetOutput& out, int n, const GraspNetConfig& cfg, double stride) {
  const Decoded d = DecodeImage(out.final[n], AnchorShapes(cfg.anchors), false, cfg.angle_head);
  std::vector<GraspRect> rects;
  const int64_t A = d.x.size(0), S_y = d.x.size(1), S_x = d.x.size(2);
  rects.reserve(A * S_y * S_x);
  for (int64_t a = 0; a < A; ++a)
    for (int64_t j = 0; j < S_y; ++j)
      for (int64_t i = 0; i < S_x; ++i) rects.push_back(RectAt(d, a, j, i, stride));
  return rects;
}

}  // namespace grasp::net
