#include <grasp/detect/depth_blob_detector.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp {

void DepthBlobOptions::Check() const {
  if (!(min_height_m > 0)) throw InputError("depth-blob: min_height_m must be positive");
  if (min_area_px < 1) throw InputError("depth-blob: min_area_px must be at least 1");
  if (!(opening_scale > 0) || !(plate_fraction > 0)) throw InputError("depth-blob: sizes must be positive");
  if (!(table_tolerance_m > 0) || ransac_iterations < 1)
    throw InputError("depth-blob: table_tolerance_m and ransac_iterations must be positive");
  if (max_candidates < 1) throw InputError("depth-blob: max_candidates must be at least 1");
  if (focal_px < 0 || gripper_max_opening_m < 0) throw InputError("depth-blob: focal and opening must be >= 0");
}

namespace {

Eigen::Matrix<double, 6, 1> Basis(double u, double v) {
  Eigen::Matrix<double, 6, 1> b;
  b << 1, u, v, u * u, u * v, v * v;
  return b;
}

}  // namespace

DepthBlobResult DetectDepthBlobs(const cv::Mat& depth, const DepthBlobOptions& opt) {
  opt.Check();
  CV_Assert(depth.type() == CV_32F);
  const int W = depth.cols, H = depth.rows;
  const double su = 1.0 / W, sv = 1.0 / H;  // normalised coordinates keep the normal equations well conditioned
  // Subsample valid pixels on a grid.
  std::vector<Eigen::Vector3d> pts;
  for (int v = 0; v < H; v += 4)
    for (int u = 0; u < W; u += 4) {
      const float d = depth.at<float>(v, u);
      if (d > 0) pts.emplace_back(u * su, v * sv, d);
    }
  if (pts.size() < 200)
    throw InputError("depth-blob: only " + std::to_string(pts.size()) + " valid depth samples; cannot fit the table");
  // RANSAC over 6-point minimal fits, so that the dominant surface (the table) wins even when walls, a floor beyond
  // the table's edge or big objects take a large share of the image; then least squares on the inliers.
  const auto fit_inliers = [&](const std::vector<size_t>& idx) {
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    for (size_t i : idx) {
      const auto x = Basis(pts[i].x(), pts[i].y());
      A += x * x.transpose();
      b += pts[i].z() * x;
    }
    return Eigen::Matrix<double, 6, 1>(A.ldlt().solve(b));
  };
  const auto inliers_of = [&](const Eigen::Matrix<double, 6, 1>& c, double tol) {
    std::vector<size_t> idx;
    for (size_t i = 0; i < pts.size(); ++i)
      if (std::fabs(pts[i].z() - Basis(pts[i].x(), pts[i].y()).dot(c)) < tol) idx.push_back(i);
    return idx;
  };
  std::mt19937_64 rng(12345);  // fixed: the same depth image always gives the same proposals
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  Eigen::Matrix<double, 6, 1> coef = Eigen::Matrix<double, 6, 1>::Zero();
  size_t best = 0;
  for (int it = 0; it < opt.ransac_iterations; ++it) {
    Eigen::Matrix<double, 6, 6> A;
    Eigen::Matrix<double, 6, 1> b;
    for (int k = 0; k < 6; ++k) {
      const auto& p = pts[pick(rng)];
      A.row(k) = Basis(p.x(), p.y()).transpose();
      b[k] = p.z();
    }
    Eigen::FullPivLU<Eigen::Matrix<double, 6, 6>> lu(A);
    if (!lu.isInvertible()) continue;
    const Eigen::Matrix<double, 6, 1> c = lu.solve(b);
    const size_t n = inliers_of(c, opt.table_tolerance_m).size();
    if (n > best) {
      best = n;
      coef = c;
    }
  }
  if (best < 6) throw InputError("depth-blob: no table surface found in the depth image");
  for (int refine = 0; refine < 3; ++refine) coef = fit_inliers(inliers_of(coef, opt.table_tolerance_m));
  double scale = 0;
  {
    std::vector<double> r;
    for (size_t i : inliers_of(coef, opt.table_tolerance_m))
      r.push_back(std::fabs(pts[i].z() - Basis(pts[i].x(), pts[i].y()).dot(coef)));
    std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
    scale = std::max(1.4826 * r[r.size() / 2], 0.0005);
  }
  DepthBlobResult res;
  res.surface_rms_m = scale;
  // Height above the fitted surface (0 at holes).
  cv::Mat h = cv::Mat::zeros(H, W, CV_32F);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float d = depth.at<float>(v, u);
      if (d > 0) h.at<float>(v, u) = static_cast<float>(Basis(u * su, v * sv).dot(coef) - d);
    }
  res.height_m = h;
  const double thr = std::max(opt.min_height_m, 4.0 * scale);
  res.mask = cv::Mat::zeros(H, W, CV_8U);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      float& hv = res.height_m.at<float>(v, u);
      if (hv > thr) res.mask.at<uchar>(v, u) = 255;
      hv = std::max(0.f, hv);
    }
  // Close first (joins a thin object broken by holes and noise), then open (removes speckle).
  cv::morphologyEx(res.mask, res.mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  cv::morphologyEx(res.mask, res.mask, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(res.mask, labels, stats, centroids, 8, CV_32S);
  struct Blob {
    int label, area;
  };
  std::vector<Blob> blobs;
  for (int i = 1; i < n; ++i) {
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    // Blobs touching the border are usually the table's edge or clutter outside the workspace.
    const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
    const int bw = stats.at<int>(i, cv::CC_STAT_WIDTH), bh = stats.at<int>(i, cv::CC_STAT_HEIGHT);
    const bool border = x <= 1 || y <= 1 || x + bw >= W - 1 || y + bh >= H - 1;
    if (area >= opt.min_area_px && !border) blobs.push_back({i, area});
  }
  std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) { return a.area > b.area; });
  if (blobs.size() > static_cast<size_t>(opt.max_candidates)) blobs.resize(opt.max_candidates);
  const double total = std::max(1, blobs.empty() ? 1 : blobs.front().area);
  for (const Blob& b : blobs) {
    std::vector<cv::Point> px;
    std::vector<float> depths;
    for (int v = stats.at<int>(b.label, cv::CC_STAT_TOP), ve = v + stats.at<int>(b.label, cv::CC_STAT_HEIGHT); v < ve;
         ++v)
      for (int u = stats.at<int>(b.label, cv::CC_STAT_LEFT), ue = u + stats.at<int>(b.label, cv::CC_STAT_WIDTH); u < ue;
           ++u)
        if (labels.at<int>(v, u) == b.label) {
          px.emplace_back(u, v);
          depths.push_back(depth.at<float>(v, u));
        }
    const cv::RotatedRect rr = cv::minAreaRect(px);
    // OpenCV's angle is that of the edge of length rr.size.width, clockwise on screen (y down).
    double narrow = rr.size.width, angle_deg = rr.angle;
    if (rr.size.height < rr.size.width) {
      narrow = rr.size.height;
      angle_deg += 90;
    }
    const double long_side = std::max(rr.size.width, rr.size.height);
    // The narrow edge's direction is the closing direction: (cos a, sin a) in y-down pixels.
    const double a = angle_deg * kPi / 180;
    GraspRect g;
    g.x = rr.center.x;
    g.y = rr.center.y;
    g.theta = WrapAngle(std::atan2(-std::sin(a), std::cos(a)));
    g.w = opt.opening_scale * narrow + opt.opening_margin_px;
    g.h = std::min(long_side, std::max(4.0, opt.plate_fraction * g.w));
    g.score = b.area / total;
    if (opt.focal_px > 0 && opt.gripper_max_opening_m > 0) {
      std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
      const double narrow_m = narrow * depths[depths.size() / 2] / opt.focal_px;
      if (narrow_m > opt.gripper_max_opening_m) g.score *= 0.01;  // too wide to grasp: after all that fit
    }
    res.grasps.push_back(g);
  }
  std::stable_sort(res.grasps.begin(), res.grasps.end(),
                   [](const GraspRect& a, const GraspRect& b) { return a.score > b.score; });
  return res;
}

}  // namespace grasp
