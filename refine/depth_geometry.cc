#include <grasp/refine/depth_geometry.h>

#include <algorithm>
#include <cmath>
#include <random>

#include <Eigen/Dense>
#include <ceres/ceres.h>
#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>

namespace grasp::refine {

cv::Mat ToZDepth(const cv::Mat& depth_m, DepthKind kind, const Intrinsics& K) {
  CV_Assert(depth_m.type() == CV_32F);
  if (kind == DepthKind::kZ) return depth_m;
  if (kind == DepthKind::kUnknown) throw InputError("depth kind unknown: say whether the depth is z or range");
  if (depth_m.cols != K.width || depth_m.rows != K.height)
    throw InputError("intrinsics are for " + std::to_string(K.width) + "x" + std::to_string(K.height) +
                     " but the depth image is " + std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows));
  cv::Mat z(depth_m.size(), CV_32F);
  for (int v = 0; v < depth_m.rows; ++v)
    for (int u = 0; u < depth_m.cols; ++u) {
      const float r = depth_m.at<float>(v, u);
      z.at<float>(v, u) = r > 0 ? static_cast<float>(K.RangeToZ(u, v, r)) : 0.f;
    }
  return z;
}

cv::Mat FillHoles(const cv::Mat& depth_m, cv::Mat* hole_mask) {
  CV_Assert(depth_m.type() == CV_32F);
  const int W = depth_m.cols, H = depth_m.rows;
  if (cv::countNonZero(depth_m > 0) == 0) throw InputError("FillHoles: the depth image holds no valid pixel");
  cv::Mat out = depth_m.clone();
  // For each hole, the nearest valid value in each of the four directions (0 when none): one running scan along
  // every row (or column), forwards or backwards.
  const auto nearest = [&](bool along_rows, bool forward) {
    cv::Mat out_dir(H, W, CV_32F, cv::Scalar(0));
    const int lines = along_rows ? H : W, len = along_rows ? W : H;
    for (int a = 0; a < lines; ++a) {
      float last = 0;
      for (int i = 0; i < len; ++i) {
        const int b = forward ? i : len - 1 - i;
        const int u = along_rows ? b : a, v = along_rows ? a : b;
        const float d = depth_m.at<float>(v, u);
        if (d > 0) last = d;
        out_dir.at<float>(v, u) = last;
      }
    }
    return out_dir;
  };
  const cv::Mat left = nearest(true, true), right = nearest(true, false);
  const cv::Mat up = nearest(false, true), down = nearest(false, false);
  if (hole_mask) *hole_mask = cv::Mat::zeros(H, W, CV_8U);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (depth_m.at<float>(v, u) > 0) continue;
      // The row's pair decides when it has both sides (stereo shadows run along rows); else any direction. A hole
      // whose two sides agree lies inside one surface (a dropout) and takes their mean; one between a near and a
      // far side is a shadow at an edge and takes the far side, the background it hides.
      const float l = left.at<float>(v, u), r = right.at<float>(v, u);
      float fill = 0.f;
      if (l > 0 && r > 0)
        fill = std::fabs(l - r) < std::max(0.006f, 0.01f * std::min(l, r)) ? 0.5f * (l + r) : std::max(l, r);
      if (fill == 0) fill = std::max({l, r, up.at<float>(v, u), down.at<float>(v, u)});
      out.at<float>(v, u) = fill;
      if (hole_mask) hole_mask->at<uchar>(v, u) = 255;
    }
  return out;
}

cv::Mat SmoothDepth(const cv::Mat& depth_m, double sigma_space_px, double sigma_range_m) {
  CV_Assert(depth_m.type() == CV_32F);
  if (!(sigma_space_px > 0 && sigma_range_m > 0)) throw InputError("SmoothDepth: sigmas must be positive");
  cv::Mat out;
  const int d = static_cast<int>(std::ceil(2.5 * sigma_space_px)) * 2 + 1;
  cv::bilateralFilter(depth_m, out, d, sigma_range_m, sigma_space_px);
  out.setTo(0, depth_m <= 0);  // holes stay holes
  return out;
}

cv::Mat ComputeNormals(const cv::Mat& z, const Intrinsics& K, int radius_px, double max_jump_m) {
  CV_Assert(z.type() == CV_32F);
  if (radius_px < 1 || !(max_jump_m > 0)) throw InputError("ComputeNormals: radius and jump must be positive");
  cv::Mat n(z.size(), CV_32FC3, cv::Scalar(0, 0, 0));
  // Back-project once.
  std::vector<Eigen::Vector3d> P(z.total());
  for (int v = 0; v < z.rows; ++v)
    for (int u = 0; u < z.cols; ++u) P[v * z.cols + u] = K.BackProject(u, v, z.at<float>(v, u));
  const int min_points = (radius_px + 1) * (radius_px + 1);
  for (int v = radius_px; v + radius_px < z.rows; ++v)
    for (int u = radius_px; u + radius_px < z.cols; ++u) {
      const float zc = z.at<float>(v, u);
      if (zc <= 0) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
      int k = 0;
      for (int dv = -radius_px; dv <= radius_px; ++dv)
        for (int du = -radius_px; du <= radius_px; ++du) {
          const float zz = z.at<float>(v + dv, u + du);
          if (zz <= 0 || std::fabs(zz - zc) > max_jump_m) continue;  // across a depth edge: another surface
          const Eigen::Vector3d& p = P[(v + dv) * z.cols + u + du];
          sum += p;
          sq += p * p.transpose();
          ++k;
        }
      if (k < min_points) continue;
      const Eigen::Vector3d mean = sum / k;
      const Eigen::Matrix3d C = sq / k - mean * mean.transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
      // A line-like neighbourhood (second eigenvalue tiny) has no defined normal.
      if (!(es.eigenvalues()[1] > 1e-12)) continue;
      Eigen::Vector3d nn = es.eigenvectors().col(0);
      if (nn.dot(P[v * z.cols + u]) > 0) nn = -nn;  // towards the camera
      n.at<cv::Vec3f>(v, u) =
          cv::Vec3f(static_cast<float>(nn.x()), static_cast<float>(nn.y()), static_cast<float>(nn.z()));
    }
  return n;
}

cv::Mat DepthEdges(const cv::Mat& z, double min_jump_m, double relative_jump) {
  CV_Assert(z.type() == CV_32F);
  cv::Mat e = cv::Mat::zeros(z.size(), CV_8U);
  const int du[4] = {1, -1, 0, 0}, dv[4] = {0, 0, 1, -1};
  for (int v = 0; v < z.rows; ++v)
    for (int u = 0; u < z.cols; ++u) {
      const float d = z.at<float>(v, u);
      if (d <= 0) continue;
      for (int k = 0; k < 4; ++k) {
        const int uu = u + du[k], vv = v + dv[k];
        if (uu < 0 || vv < 0 || uu >= z.cols || vv >= z.rows) continue;
        const float o = z.at<float>(vv, uu);
        if (o <= 0) continue;
        // This pixel is nearer than its neighbour by more than the jump: it is on an object's boundary.
        if (o - d > std::max(min_jump_m, relative_jump * d)) {
          e.at<uchar>(v, u) = 255;
          break;
        }
      }
    }
  return e;
}

cv::Mat EdgeDistance(const cv::Mat& edges) {
  CV_Assert(edges.type() == CV_8U);
  cv::Mat inv = edges == 0, dist;
  cv::distanceTransform(inv, dist, cv::DIST_L2, cv::DIST_MASK_PRECISE);
  return dist;
}

TablePlaneResult FitTablePlane(const cv::Mat& z, const Intrinsics& K, const TablePlaneOptions& opt) {
  CV_Assert(z.type() == CV_32F);
  if (!(opt.inlier_tolerance_m > 0) || opt.iterations < 1 || opt.stride_px < 1)
    throw InputError("FitTablePlane: tolerance, iterations and stride must be positive");
  if (!(opt.roi_fraction > 0 && opt.roi_fraction <= 1)) throw InputError("FitTablePlane: roi_fraction in (0, 1]");
  std::vector<Eigen::Vector3d> pts;
  const int u0 = static_cast<int>(z.cols * (1 - opt.roi_fraction) / 2),
            v0 = static_cast<int>(z.rows * (1 - opt.roi_fraction) / 2);
  for (int v = v0; v < z.rows - v0; v += opt.stride_px)
    for (int u = u0; u < z.cols - u0; u += opt.stride_px)
      if (z.at<float>(v, u) > 0) pts.push_back(K.BackProject(u, v, z.at<float>(v, u)));
  if (pts.size() < 50) throw InputError("FitTablePlane: fewer than 50 valid depth samples");
  std::mt19937_64 rng(opt.seed);
  std::uniform_int_distribution<size_t> pick(0, pts.size() - 1);
  const auto count = [&](const Plane& p) {
    size_t n = 0;
    for (const auto& q : pts) n += std::fabs(p.SignedDistance(q)) < opt.inlier_tolerance_m;
    return n;
  };
  Plane best;
  size_t best_n = 0;
  for (int it = 0; it < opt.iterations; ++it) {
    const Eigen::Vector3d a = pts[pick(rng)], b = pts[pick(rng)], c = pts[pick(rng)];
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() < 1e-9) continue;
    n.normalize();
    Plane p{n, -n.dot(a)};
    const size_t k = count(p);
    if (k > best_n) {
      best_n = k;
      best = p;
    }
  }
  TablePlaneResult res;
  // Least squares on the inliers (smallest singular vector of the centred points), twice.
  for (int refine = 0; refine < 2; ++refine) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    std::vector<Eigen::Vector3d> in;
    for (const auto& q : pts)
      if (std::fabs(best.SignedDistance(q)) < opt.inlier_tolerance_m) in.push_back(q);
    if (in.size() < 3) break;
    for (const auto& q : in) mean += q;
    mean /= static_cast<double>(in.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const auto& q : in) C += (q - mean) * (q - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
    Eigen::Vector3d n = es.eigenvectors().col(0);
    if (n.dot(mean) > 0) n = -n;  // towards the camera (at the origin)
    best = Plane{n, -n.dot(mean)};
  }
  double ss = 0;
  size_t k = 0;
  for (const auto& q : pts) {
    const double d = best.SignedDistance(q);
    if (std::fabs(d) < opt.inlier_tolerance_m) {
      ss += d * d;
      ++k;
    }
  }
  res.plane = best;
  res.inlier_fraction = static_cast<double>(k) / pts.size();
  res.rms_m = k ? std::sqrt(ss / k) : 0;
  if (res.inlier_fraction < 0.2)
    throw InputError("FitTablePlane: only " + std::to_string(static_cast<int>(100 * res.inlier_fraction)) +
                     " % of the depth lies on one plane; no table in view?");
  return res;
}

namespace {

// Range residual of one pixel against a table plane seen through intrinsics (f, cx, cy) (depth_geometry.h):
//   e = r_obs - r_plane(u, v),   r_plane = -d / (n . ray(u, v)),
//   ray = (x, y, 1) / sqrt(x^2 + y^2 + 1),  x = (u - cx) / f,  y = (v - cy) / f,
// with the plane's normal kept as n = (a, b, -1) (a table in view faces the camera, so n's z is not 0) and its
// offset d; parameters k = (f, cx, cy) and q = (a, b, d).
struct RangePlaneResidual {
  double u, v, r;
  template <typename T>
  bool operator()(const T* const k, const T* const q, T* e) const {
    using std::sqrt;
    const T x = (T(u) - k[1]) / k[0], y = (T(v) - k[2]) / k[0];
    const T n_dot_ray = (q[0] * x + q[1] * y - T(1.0)) / sqrt(x * x + y * y + T(1.0));
    e[0] = T(r) + q[2] / n_dot_ray;
    return true;
  }
};

double PlaneRange(const double* k, const double* q, double u, double v) {
  double e;
  RangePlaneResidual{u, v, 0.0}(k, q, &e);
  return -e;
}

}  // namespace

void RangeIntrinsicsOptions::Check() const {
  if (stride_px < 1 || !(loss_scale_m > 0) || max_iterations < 1 || !(within_m > 0))
    throw InputError("range intrinsics: stride, loss scale, iterations and within_m must be positive");
  if (!(min_focal_px > 0 && max_focal_px > min_focal_px))
    throw InputError("range intrinsics: the focal range must be positive and ordered");
}

RangeIntrinsicsFit FitRangeIntrinsics(const cv::Mat& range_m, const Intrinsics& start,
                                      const RangeIntrinsicsOptions& opt) {
  CV_Assert(range_m.type() == CV_32F);
  opt.Check();
  start.Check();
  if (range_m.cols != start.width || range_m.rows != start.height)
    throw InputError("range intrinsics: the image is " + std::to_string(range_m.cols) + "x" +
                     std::to_string(range_m.rows) + " but the starting intrinsics are for " +
                     std::to_string(start.width) + "x" + std::to_string(start.height));
  // The starting plane: a robust fit through the starting intrinsics on the central half, where a bent table is
  // still nearly flat.
  TablePlaneOptions po;
  po.roi_fraction = 0.5;
  po.inlier_tolerance_m = 0.006;
  const TablePlaneResult t0 = FitTablePlane(ToZDepth(range_m, DepthKind::kRange, start), start, po);
  double k[3] = {std::sqrt(start.fx * start.fy), start.cx, start.cy};
  const Eigen::Vector3d& n = t0.plane.normal;
  if (std::fabs(n.z()) < 1e-6) throw InputError("range intrinsics: the table plane is seen edge-on");
  double q[3] = {n.x() / -n.z(), n.y() / -n.z(), t0.plane.offset_m / -n.z()};

  struct Sample {
    double u, v, r;
  };
  std::vector<Sample> samples;
  for (int v = 0; v < range_m.rows; v += opt.stride_px)
    for (int u = 0; u < range_m.cols; u += opt.stride_px) {
      const float r = range_m.at<float>(v, u);
      if (r > 0 && std::isfinite(r)) samples.push_back({double(u), double(v), double(r)});
    }
  if (samples.size() < 100) throw InputError("range intrinsics: fewer than 100 valid depth samples");
  const auto stats = [&](double* median, double* within) {
    std::vector<double> e;
    e.reserve(samples.size());
    size_t in = 0;
    for (const auto& s : samples) {
      e.push_back(std::fabs(s.r - PlaneRange(k, q, s.u, s.v)));
      in += e.back() < opt.within_m;
    }
    std::nth_element(e.begin(), e.begin() + e.size() / 2, e.end());
    *median = e[e.size() / 2];
    *within = static_cast<double>(in) / samples.size();
  };
  RangeIntrinsicsFit fit;
  stats(&fit.median_residual_before_m, &fit.within_before);

  ceres::Problem problem;
  for (const auto& s : samples)
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<RangePlaneResidual, 1, 3, 3>(new RangePlaneResidual{s.u, s.v, s.r}),
        new ceres::CauchyLoss(opt.loss_scale_m), k, q);
  problem.SetParameterLowerBound(k, 0, opt.min_focal_px);
  problem.SetParameterUpperBound(k, 0, opt.max_focal_px);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = opt.max_iterations;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  ceres::Solver::Summary sum;
  ceres::Solve(so, &problem, &sum);
  fit.converged = sum.termination_type == ceres::CONVERGENCE && std::isfinite(k[0] + k[1] + k[2] + q[0] + q[1] + q[2]);
  stats(&fit.median_residual_after_m, &fit.within_after);

  fit.intrinsics = start;
  fit.intrinsics.fx = fit.intrinsics.fy = k[0];
  fit.intrinsics.cx = k[1];
  fit.intrinsics.cy = k[2];
  // n . p + d = 0 with n = (a, b, -1), scaled to a unit normal that points towards the camera: the camera centre
  // (the origin) is then on the plane's positive side, n . 0 + d = d > 0.
  Eigen::Vector3d nn(q[0], q[1], -1.0);
  double d = q[2];
  const double len = nn.norm();
  nn /= len;
  d /= len;
  if (d < 0) {
    nn = -nn;
    d = -d;
  }
  fit.table = Plane{nn, d};
  return fit;
}

DatasetRangeIntrinsics EstimateDatasetRangeIntrinsics(const std::vector<cv::Mat>& range_images, const Intrinsics& start,
                                                      const RangeIntrinsicsOptions& opt) {
  if (range_images.empty()) throw InputError("range intrinsics: no images to estimate from");
  DatasetRangeIntrinsics out;
  std::vector<double> f, cx, cy;
  for (const cv::Mat& im : range_images) {
    out.fits.push_back(FitRangeIntrinsics(im, start, opt));
    const RangeIntrinsicsFit& g = out.fits.back();
    if (!g.Improved()) continue;
    f.push_back(g.intrinsics.fx);
    cx.push_back(g.intrinsics.cx);
    cy.push_back(g.intrinsics.cy);
  }
  out.used = static_cast<int>(f.size());
  if (f.empty())
    throw InputError("range intrinsics: no image's fit flattened its table; the intrinsics cannot be determined");
  const auto median = [](std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  out.intrinsics = start;
  out.intrinsics.fx = out.intrinsics.fy = median(f);
  out.intrinsics.cx = median(cx);
  out.intrinsics.cy = median(cy);
  return out;
}

cv::Mat HeightAboveTable(const cv::Mat& z, const Intrinsics& K, const Plane& table) {
  CV_Assert(z.type() == CV_32F);
  cv::Mat h = cv::Mat::zeros(z.size(), CV_32F);
  for (int v = 0; v < z.rows; ++v)
    for (int u = 0; u < z.cols; ++u) {
      const float d = z.at<float>(v, u);
      if (d > 0) h.at<float>(v, u) = static_cast<float>(table.SignedDistance(K.BackProject(u, v, d)));
    }
  return h;
}

}  // namespace grasp::refine
