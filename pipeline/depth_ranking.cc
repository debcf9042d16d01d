#include <grasp/pipeline/depth_ranking.h>

#include <algorithm>
#include <cmath>
#include <numeric>

namespace grasp::pipeline {

namespace {

// Object pixels may be cut by a pixel or two of missing depth: a gap up to this long does not end the object.
constexpr int kGapPx = 2;

// Distance from (x, y) to the last pixel of object `label` along the unit step (dx, dy), gaps of kGapPx allowed,
// plus half a pixel (the pixel's own half).
double Reach(const refine::TabletopSegmentation& seg, int label, double x, double y, double dx, double dy) {
  const int limit = seg.labels.cols + seg.labels.rows;
  int last = 0, gap = 0;
  for (int i = 1; i < limit; ++i) {
    if (seg.LabelAt(x + i * dx, y + i * dy) == label) {
      last = i, gap = 0;
    } else if (++gap > kGapPx) {
      break;
    }
  }
  return last + 0.5;
}

}  // namespace

DepthFeatures MeasureOnObject(const GraspRect& g, const refine::TabletopSegmentation& seg,
                              const DepthRankOptions& opt) {
  DepthFeatures f;
  f.label = seg.LabelAt(g.x, g.y);
  f.score = g.score - (opt.w_loose + opt.w_centre + opt.w_wide);
  if (f.label <= 0) return f;
  const Vec2 u = g.ClosingAxis();
  const double plus = Reach(seg, f.label, g.x, g.y, u.x(), u.y());
  const double minus = Reach(seg, f.label, g.x, g.y, -u.x(), -u.y());
  f.extent_px = plus + minus;
  f.offset_px = 0.5 * std::abs(plus - minus);
  f.narrowest_px = f.extent_px;
  const int n = std::max(1, opt.directions);
  for (int k = 0; k < n; ++k) {
    const double a = M_PI * k / n, dx = std::cos(a), dy = std::sin(a);
    f.narrowest_px =
        std::min(f.narrowest_px, Reach(seg, f.label, g.x, g.y, dx, dy) + Reach(seg, f.label, g.x, g.y, -dx, -dy));
  }
  const double fill = g.w > 0 ? f.extent_px / g.w : 1.0;
  f.loose = opt.loose_below > 0 ? std::clamp((opt.loose_below - fill) / opt.loose_below, 0.0, 1.0) : 0.0;
  f.off_centre = std::min(1.0, f.offset_px / (0.5 * f.extent_px));
  f.wide = std::clamp((f.extent_px - f.narrowest_px) / f.narrowest_px, 0.0, 1.0);
  f.score = g.score - opt.w_loose * f.loose - opt.w_centre * f.off_centre - opt.w_wide * f.wide;
  return f;
}

std::vector<GraspRect> SortByDepth(const std::vector<GraspRect>& ranked, const refine::TabletopSegmentation& seg,
                                   const DepthRankOptions& opt, std::vector<DepthFeatures>* features) {
  std::vector<DepthFeatures> f;
  f.reserve(ranked.size());
  for (const GraspRect& g : ranked) f.push_back(MeasureOnObject(g, seg, opt));
  std::vector<size_t> order(ranked.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&f](size_t a, size_t b) { return f[a].score > f[b].score; });
  std::vector<GraspRect> out;
  out.reserve(ranked.size());
  if (features) features->clear();
  for (size_t i : order) {
    out.push_back(ranked[i]);
    if (features) features->push_back(f[i]);
  }
  return out;
}

}  // namespace grasp::pipeline
