// Training frames for the tests of detect/net: one object-like bright bar per frame, its grasp across it.
#pragma once

#include <random>
#include <vector>

#include <opencv2/imgproc.hpp>

#include <grasp/core/math.h>
#include <grasp/detect/net/trainer.h>

namespace grasp::net {

inline std::vector<TrainSample> BarSamples(int n, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<TrainSample> out;
  for (int i = 0; i < n; ++i) {
    TrainSample s;
    s.id = "bar" + std::to_string(i);
    s.encoded = cv::Mat(480, 640, CV_8UC3, cv::Scalar(60, 60, 128));
    GraspRect bar{280 + 80 * u(rng), 200 + 80 * u(rng), kPi * u(rng), 120, 30, 1};
    std::vector<cv::Point> pts;
    for (const Vec2& p : ToCorners(bar)) pts.emplace_back(int(p.x()), int(p.y()));
    cv::fillConvexPoly(s.encoded, pts, cv::Scalar(200, 200, 230));
    GraspRect g = bar;  // across the bar: closing along the bar's short side
    g.theta = WrapAngle(bar.theta + kPi / 2), g.w = 45, g.h = 20;
    s.positives = {g};
    s.labelled = {MakeLabelled(g)};
    out.push_back(s);
  }
  return out;
}

}  // namespace grasp::net
