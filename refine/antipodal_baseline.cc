#include "refine/antipodal_baseline.h"

#include <algorithm>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

namespace grasp::refine {

AntipodalBaselinePrepared PrepareAntipodalBaseline(const cv::Mat& z, const Intrinsics& K,
                                                   const AntipodalBaselineOptions& opt) {
  AntipodalBaselinePrepared p;
  p.K = K;
  p.z = z;
  cv::Mat blurred;
  cv::GaussianBlur(z, blurred, cv::Size(0, 0), opt.blur_sigma_px);
  cv::Sobel(blurred, p.gx, CV_32F, 1, 0, 3, 1.0 / 8);
  cv::Sobel(blurred, p.gy, CV_32F, 0, 1, 3, 1.0 / 8);
  cv::Mat mag;
  cv::magnitude(p.gx, p.gy, mag);
  p.edges = mag > opt.edge_gradient_m_per_px;
  return p;
}

namespace {

struct Sample {
  double x, y, theta;
  double score = -1e9;
  bool valid = false;
  Eigen::Vector2d c1, c2;
  double a1 = 0, a2 = 0;
};

// Contacts for a grasp line: from each end of the gripper's full width, march inwards to the first edge pixel.
void Evaluate(const AntipodalBaselinePrepared& p, const GripperModel& g, double mu, Sample* s) {
  const int W = p.z.cols, H = p.z.rows;
  const int cu = std::clamp(static_cast<int>(std::lround(s->x)), 0, W - 1);
  const int cv_ = std::clamp(static_cast<int>(std::lround(s->y)), 0, H - 1);
  const double half_px = 0.5 * g.max_opening_m * p.K.fx / std::max(1e-3f, p.z.at<float>(cv_, cu));
  const Eigen::Vector2d u(std::cos(s->theta), -std::sin(s->theta));  // closing direction in pixels (y down)
  const Eigen::Vector2d c(s->x, s->y);
  const auto march = [&](double side, Eigen::Vector2d* hit, Eigen::Vector2d* normal) {
    for (double t = half_px; t > 0; t -= 0.5) {
      const Eigen::Vector2d q = c + side * t * u;
      const int qu = static_cast<int>(std::lround(q.x())), qv = static_cast<int>(std::lround(q.y()));
      if (qu < 0 || qv < 0 || qu >= W || qv >= H) continue;
      if (p.edges.at<uchar>(qv, qu)) {
        *hit = q;
        *normal = Eigen::Vector2d(p.gx.at<float>(qv, qu), p.gy.at<float>(qv, qu)).normalized();  // outward
        return true;
      }
    }
    return false;
  };
  Eigen::Vector2d n1, n2;
  s->valid = false;
  if (!march(1, &s->c1, &n1) || !march(-1, &s->c2, &n2)) return;
  s->a1 = std::acos(std::clamp(n1.dot(u), -1.0, 1.0));
  s->a2 = std::acos(std::clamp(n2.dot(-u), -1.0, 1.0));
  const double cone = std::atan(mu);
  s->valid = s->a1 < cone && s->a2 < cone;
  s->score = -(s->a1 + s->a2);
}

}  // namespace

AntipodalBaselineResult RunAntipodalBaseline(const AntipodalBaselinePrepared& p, const GraspRect& input,
                                             const GripperModel& gripper, const AntipodalBaselineOptions& opt) {
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> n(0, 1);
  double mean[3] = {input.x, input.y, input.theta};
  double sd[3] = {opt.sigma_center_px, opt.sigma_center_px, opt.sigma_angle_deg * M_PI / 180};
  Sample best;
  {
    Sample s{input.x, input.y, input.theta};
    Evaluate(p, gripper, opt.friction_mu, &s);
    if (s.valid) best = s;
  }
  for (int it = 0; it < opt.iterations; ++it) {
    std::vector<Sample> pop;
    for (int k = 0; k < opt.samples; ++k) {
      Sample s{mean[0] + sd[0] * n(rng), mean[1] + sd[1] * n(rng), mean[2] + sd[2] * n(rng)};
      Evaluate(p, gripper, opt.friction_mu, &s);
      pop.push_back(s);
    }
    std::sort(pop.begin(), pop.end(), [](const Sample& a, const Sample& b) {
      return a.valid != b.valid ? a.valid : a.score > b.score;
    });
    if (pop.front().valid && (!best.valid || pop.front().score > best.score)) best = pop.front();
    // Refit to the elite (valid samples first).
    const int e = std::max(2, std::min(opt.elite, static_cast<int>(pop.size())));
    for (int d = 0; d < 3; ++d) {
      double m = 0, v = 0;
      for (int k = 0; k < e; ++k) m += (d == 0 ? pop[k].x : d == 1 ? pop[k].y : pop[k].theta);
      m /= e;
      for (int k = 0; k < e; ++k) {
        const double x = (d == 0 ? pop[k].x : d == 1 ? pop[k].y : pop[k].theta) - m;
        v += x * x;
      }
      mean[d] = m;
      sd[d] = std::max(std::sqrt(v / e), d == 2 ? 0.005 : 0.3);
    }
  }
  AntipodalBaselineResult r;
  r.found = best.valid;
  if (!best.valid) {
    r.rect = input;
    return r;
  }
  const Eigen::Vector2d mid = 0.5 * (best.c1 + best.c2), d = best.c1 - best.c2;
  r.rect = input;
  r.rect.x = mid.x();
  r.rect.y = mid.y();
  r.rect.theta = WrapAngle(std::atan2(-d.y(), d.x()));
  r.rect.w = d.norm();
  r.contact1 = best.c1;
  r.contact2 = best.c2;
  r.angle1_rad = best.a1;
  r.angle2_rad = best.a2;
  // Contact separation in metres: back-project both contacts at the depth a pixel inside each (on the object).
  const auto depth_at = [&](const Eigen::Vector2d& q, const Eigen::Vector2d& inward) {
    const Eigen::Vector2d s = q + 1.5 * inward.normalized();
    const int u = std::clamp(static_cast<int>(std::lround(s.x())), 0, p.z.cols - 1);
    const int v = std::clamp(static_cast<int>(std::lround(s.y())), 0, p.z.rows - 1);
    return static_cast<double>(p.z.at<float>(v, u));
  };
  const double z1 = depth_at(best.c1, -d), z2 = depth_at(best.c2, d);
  r.opening_mm = (p.K.BackProject(best.c1.x(), best.c1.y(), z1) - p.K.BackProject(best.c2.x(), best.c2.y(), z2)).norm() * 1000;
  return r;
}

}  // namespace grasp::refine
