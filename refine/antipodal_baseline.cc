#include <grasp/refine/antipodal_baseline.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include <grasp/core/math.h>

namespace grasp::refine {

AntipodalBaselinePrepared PrepareAntipodalBaseline(const cv::Mat& z, const Intrinsics& K,
                                                   const AntipodalBaselineOptions& opt) {
  AntipodalBaselinePrepared p;
  p.options = opt;
  p.intrinsics = K;
  p.z_filled = z;
  const double f = 0.5 * (K.fx + K.fy);
  // The blur's width in pixels: blur_sigma_mm at the median depth (a pixel there spans z / f metres).
  double sigma_px = opt.blur_sigma_px;
  if (!opt.pixel_units) {
    // Every fourth pixel each way (not detect's MedianValidDepth over all of them: that costs about 2 ms more an
    // image for a blur within a fraction of a percent, and the bench figures of docs/results.md are this one's).
    std::vector<float> valid;
    for (int v = 0; v < z.rows; v += 4)
      for (int u = 0; u < z.cols; u += 4)
        if (const float d = z.at<float>(v, u); d > 0) valid.push_back(d);
    double z_median = 0;
    if (!valid.empty()) {
      std::nth_element(valid.begin(), valid.begin() + valid.size() / 2, valid.end());
      z_median = valid[valid.size() / 2];
    }
    sigma_px = std::isfinite(z_median) && z_median > 0 ? opt.blur_sigma_mm / 1000 * f / z_median : opt.blur_sigma_px;
  }
  cv::Mat blurred;
  cv::GaussianBlur(z, blurred, cv::Size(0, 0), sigma_px);
  cv::Sobel(blurred, p.gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(blurred, p.gy, CV_32F, 0, 1, 3, 1.0 / 8);
  cv::Mat mag;
  cv::magnitude(p.gx, p.gy, mag);
  if (opt.pixel_units) {
    p.edges = mag > opt.edge_gradient_m_per_px;
  } else {
    // The slope: depth per pixel over the pixel's width at its own depth (z / f metres).
    cv::Mat slope;
    cv::divide(mag * f, cv::max(blurred, 1e-3), slope);
    p.edges = (slope > opt.edge_slope) & (blurred > 0);
  }
  return p;
}

namespace {

// An antipodal pair of edge pixels: a grasp candidate.
struct Pair {
  Eigen::Vector2d c1, c2;
  double x = 0, y = 0, theta = 0;  // midpoint and closing angle (ours: counter-clockwise on screen)
  double a1 = 0, a2 = 0;           // contact normals against the line
  double quality = 0;              // -(a1 + a2): the better aligned, the higher
};

}  // namespace

AntipodalBaselineResult RunAntipodalBaseline(const AntipodalBaselinePrepared& p, const GraspRect& input,
                                             const GripperModel& gripper, const AntipodalBaselineOptions& opt) {
  std::mt19937_64 rng(opt.seed);
  const int W = p.z_filled.cols, H = p.z_filled.rows;
  const int cu = std::clamp(static_cast<int>(std::lround(input.x)), 0, W - 1);
  const int cv_ = std::clamp(static_cast<int>(std::lround(input.y)), 0, H - 1);
  const double px_per_m = p.intrinsics.fx / std::max(1e-3f, p.z_filled.at<float>(cv_, cu));
  const double max_w = gripper.max_opening_m * px_per_m, min_w = 0.002 * px_per_m;
  // 1. Edge pixels with their outward normals in the region the input's uncertainty reaches.
  const double radius = 0.5 * max_w + 2.5 * opt.sigma_center_px;
  struct Edge {
    Eigen::Vector2d p, n;
  };
  std::vector<Edge> edges;
  for (int v = std::max(0, static_cast<int>(input.y - radius));
       v <= std::min(H - 1, static_cast<int>(input.y + radius)); ++v)
    for (int u = std::max(0, static_cast<int>(input.x - radius));
         u <= std::min(W - 1, static_cast<int>(input.x + radius)); ++u) {
      if (!p.edges.at<uchar>(v, u)) continue;
      if (std::hypot(u - input.x, v - input.y) > radius) continue;
      const Eigen::Vector2d g(p.gx.at<float>(v, u), p.gy.at<float>(v, u));
      edges.push_back({Eigen::Vector2d(u, v), g.normalized()});
    }
  if (edges.size() > static_cast<size_t>(opt.max_edge_pixels)) {  // a uniform subsample, as Dex-Net's sampler does
    std::shuffle(edges.begin(), edges.end(), rng);
    edges.resize(opt.max_edge_pixels);
  }
  // 2. Every pair within the gripper's width whose normals both pass the friction-cone test.
  const double cone = std::atan(opt.friction_mu);
  std::vector<Pair> pairs;
  for (size_t i = 0; i < edges.size(); ++i)
    for (size_t j = i + 1; j < edges.size(); ++j) {
      const Eigen::Vector2d d = edges[j].p - edges[i].p;
      const double len = d.norm();
      if (len < min_w || len > max_w) continue;
      const Eigen::Vector2d line = d / len;
      // The jaw at p_i pushes along +line, so its outward normal should point along -line; p_j's along +line.
      const double a1 = std::acos(std::clamp(edges[i].n.dot(-line), -1.0, 1.0));
      const double a2 = std::acos(std::clamp(edges[j].n.dot(line), -1.0, 1.0));
      if (a1 > cone || a2 > cone) continue;
      Pair pr;
      pr.c1 = edges[i].p;
      pr.c2 = edges[j].p;
      const Eigen::Vector2d mid = 0.5 * (pr.c1 + pr.c2);
      pr.x = mid.x();
      pr.y = mid.y();
      pr.theta = WrapAngle(std::atan2(-d.y(), d.x()));
      pr.a1 = a1;
      pr.a2 = a2;
      pr.quality = -(a1 + a2);
      pairs.push_back(pr);
    }
  AntipodalBaselineResult r;
  r.rect = input;
  if (pairs.empty()) return r;
  // 3. Cross-entropy method seeded around the input: the initial population drawn from the antipodal pairs with
  //    a Gaussian weight around the input grasp; elites refit the Gaussian; new samples snap to the nearest pair.
  const double sa = opt.sigma_angle_deg * kPi / 180;
  std::vector<double> weight(pairs.size());
  for (size_t k = 0; k < pairs.size(); ++k) {
    const double dx = (pairs[k].x - input.x) / opt.sigma_center_px, dy = (pairs[k].y - input.y) / opt.sigma_center_px;
    const double da = AngleDiffModPi(pairs[k].theta, input.theta) / sa;
    weight[k] = std::exp(-0.5 * (dx * dx + dy * dy + da * da)) + 1e-12;
  }
  std::discrete_distribution<size_t> draw(weight.begin(), weight.end());
  std::vector<size_t> pop;
  for (int k = 0; k < opt.initial_samples; ++k) pop.push_back(draw(rng));
  const auto nearest = [&](double x, double y, double th) {
    size_t best = 0;
    double bd = 1e18;
    for (size_t k = 0; k < pairs.size(); ++k) {
      const double dx = pairs[k].x - x, dy = pairs[k].y - y;
      const double da = AngleDiffModPi(pairs[k].theta, th) / sa * opt.sigma_center_px;
      const double d = dx * dx + dy * dy + da * da;
      if (d < bd) {
        bd = d;
        best = k;
      }
    }
    return best;
  };
  size_t best = pop.front();
  std::normal_distribution<double> n(0, 1);
  for (int it = 0; it < opt.iterations; ++it) {
    std::sort(pop.begin(), pop.end(), [&](size_t a, size_t b) { return pairs[a].quality > pairs[b].quality; });
    if (pairs[pop.front()].quality > pairs[best].quality) best = pop.front();
    const int e = std::max(2, static_cast<int>(pop.size() * opt.elite_fraction));
    double m[3] = {0, 0, 0}, v[3] = {0, 0, 0};
    const double th0 = pairs[pop.front()].theta;  // angles averaged around the best, modulo pi
    const auto rel = [&](size_t k) { return std::remainder(pairs[k].theta - th0, kPi); };
    for (int k = 0; k < e; ++k) {
      m[0] += pairs[pop[k]].x;
      m[1] += pairs[pop[k]].y;
      m[2] += rel(pop[k]);
    }
    for (double& x : m) x /= e;
    for (int k = 0; k < e; ++k) {
      v[0] += std::pow(pairs[pop[k]].x - m[0], 2);
      v[1] += std::pow(pairs[pop[k]].y - m[1], 2);
      v[2] += std::pow(rel(pop[k]) - m[2], 2);
    }
    const double s[3] = {std::sqrt(v[0] / e) + 0.3, std::sqrt(v[1] / e) + 0.3, std::sqrt(v[2] / e) + 0.01};
    pop.clear();
    for (int k = 0; k < opt.resamples; ++k)
      pop.push_back(nearest(m[0] + s[0] * n(rng), m[1] + s[1] * n(rng), th0 + m[2] + s[2] * n(rng)));
  }
  for (size_t k : pop)
    if (pairs[k].quality > pairs[best].quality) best = k;
  const Pair& b = pairs[best];
  r.found = true;
  const Eigen::Vector2d d = b.c2 - b.c1;
  r.rect.x = b.x;
  r.rect.y = b.y;
  r.rect.theta = b.theta;
  r.rect.w = d.norm();
  r.contact1 = b.c1;
  r.contact2 = b.c2;
  r.angle1_rad = b.a1;
  r.angle2_rad = b.a2;
  // Contact separation in metres: back-project both contacts at the depth a pixel inside each (on the object).
  const auto depth_at = [&](const Eigen::Vector2d& q, const Eigen::Vector2d& inward) {
    const Eigen::Vector2d s = q + 1.5 * inward.normalized();
    const int u = std::clamp(static_cast<int>(std::lround(s.x())), 0, W - 1);
    const int v = std::clamp(static_cast<int>(std::lround(s.y())), 0, H - 1);
    return static_cast<double>(p.z_filled.at<float>(v, u));
  };
  const double z1 = depth_at(b.c1, d), z2 = depth_at(b.c2, -d);
  r.opening_mm =
      (p.intrinsics.BackProject(b.c1.x(), b.c1.y(), z1) - p.intrinsics.BackProject(b.c2.x(), b.c2.y(), z2)).norm() *
      1000;
  return r;
}

}  // namespace grasp::refine
