// The scene and the rectangle's lift into the table frame (refiner.h: PrepareScene, LiftRect, ObjectExtent).
#include <grasp/refine/refiner.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>

#include <ceres/ceres.h>
#include <nlopt.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/refine/refine_internal.h>

namespace grasp::refine {

PreparedScene PrepareScene(const cv::Mat& depth_m, DepthKind kind, const Intrinsics& K, const RefineOptions& opt,
                           bool approximate_intrinsics) {
  opt.Check();
  K.Check();
  if (depth_m.cols != K.width || depth_m.rows != K.height)
    throw InputError("depth image is " + std::to_string(depth_m.cols) + "x" + std::to_string(depth_m.rows) +
                     " but the intrinsics are for " + std::to_string(K.width) + "x" + std::to_string(K.height));
  PreparedScene s;
  s.intrinsics = K;
  s.depth_kind = kind;
  s.approximate = approximate_intrinsics;
  auto t0 = std::chrono::steady_clock::now();
  const auto lap = [&t0](double* ms) {
    const auto t = std::chrono::steady_clock::now();
    *ms = std::chrono::duration<double, std::milli>(t - t0).count();
    t0 = t;
  };
  const cv::Mat z = ToZDepth(depth_m, kind, K);
  lap(&s.timings.z_depth_ms);
  s.z_filled = FillHoles(z);
  lap(&s.timings.fill_ms);
  TablePlaneOptions table = opt.table;
  if (approximate_intrinsics) {  // a range image through nominal intrinsics: fit the flat middle, more loosely
    table.roi_fraction = std::min(table.roi_fraction, 0.5);
    table.inlier_tolerance_m = std::max(table.inlier_tolerance_m, 0.006);
  }
  s.table = FitTablePlane(z, K, table);
  lap(&s.timings.table_ms);
  s.map = BuildHeightMap(s.z_filled, K, s.table.plane, s.table.rms_m, opt.height_map);
  lap(&s.timings.height_map_ms);
  s.height_m = HeightAboveTable(s.z_filled, K, s.table.plane);
  lap(&s.timings.heights_ms);
  return s;
}

std::optional<std::array<double, 4>> LiftRect(const PreparedScene& scene, const GraspRect& rect) {
  const cv::Mat& z = scene.z_filled;
  const int u = static_cast<int>(std::lround(rect.x)), v = static_cast<int>(std::lround(rect.y));
  if (u < 0 || v < 0 || u >= z.cols || v >= z.rows) return std::nullopt;
  // The tallest surface inside the rectangle.
  const Vec2 a = rect.ClosingAxis() * (rect.w / 2), b = rect.PlateAxis() * (rect.h / 2);
  double top = 0;
  for (int i = -4; i <= 4; ++i)
    for (int j = -2; j <= 2; ++j) {
      const Vec2 q = rect.Center() + a * (i / 4.0) + b * (j / 2.0);
      const int qu = static_cast<int>(std::lround(q.x())), qv = static_cast<int>(std::lround(q.y()));
      if (qu < 0 || qv < 0 || qu >= z.cols || qv >= z.rows) continue;
      top = std::max(top, static_cast<double>(scene.height_m.at<float>(qv, qu)));
    }
  const HeightMap& m = *scene.map;
  const Eigen::Isometry3d table_from_camera = m.camera_from_table.inverse();
  const auto at_height = [&](double px, double py) -> std::optional<Eigen::Vector3d> {
    const Eigen::Vector3d o = table_from_camera.translation();
    const Eigen::Vector3d d = table_from_camera.linear() * scene.intrinsics.Ray(px, py);
    if (std::fabs(d.z()) < 1e-9) return std::nullopt;
    const double t = (top - o.z()) / d.z();
    if (!(t > 0)) return std::nullopt;
    return Eigen::Vector3d(o + t * d);
  };
  const auto c = at_height(rect.x, rect.y), e1 = at_height(rect.x + a.x(), rect.y + a.y()),
             e0 = at_height(rect.x - a.x(), rect.y - a.y());
  if (!c || !e1 || !e0) return std::nullopt;
  const Eigen::Vector3d axis = *e1 - *e0;
  return std::array<double, 4>{c->x(), c->y(), std::atan2(axis.y(), axis.x()), 0.5 * axis.head<2>().norm()};
}

std::optional<std::pair<double, double>> ObjectExtent(const HeightMap& map, double X, double Y, double phi,
                                                      double reach) {
  // The outline is the zero level of the signed distance field (the same the residuals see), sampled every cell
  // along the line, the crossing interpolated between the two samples around it. The march skips the samples that
  // cannot change sign: a distance field changes by at most its distance over that distance, so from a sample
  // with |sdf| = d the next floor(kSafe d / step) samples keep its sign (kSafe < 1 allows for the interpolant's
  // overshoot). That finds the same samples as stepping every cell, with a few lookups instead of a hundred.
  constexpr double kSafe = 0.7;
  const double ux = std::cos(phi), uy = std::sin(phi), step = map.res;
  const auto f = [&](double t) { return map.Sdf(X + t * ux, Y + t * uy); };
  const auto skip = [&](double value) { return std::max(1, static_cast<int>(kSafe * std::fabs(value) / step)); };
  const auto cross = [&](double t_in, double t_out) {  // linear interpolation of the zero between two samples
    const double a = f(t_in), b = f(t_out);
    return a == b ? t_in : t_in + (t_out - t_in) * a / (a - b);
  };
  if (f(0) < 0) {  // on the object: march out both ways to the last sample inside
    const auto out = [&](double dir) {
      double t = 0;
      while (std::fabs(t) < reach) {
        const double next = f(t + dir * step);
        if (next >= 0) break;
        for (int k = skip(next); k > 0 && std::fabs(t) < reach; --k) t += dir * step;
      }
      return t;
    };
    const double tp = out(1), tm = out(-1);
    if (tp >= reach || tm <= -reach) return std::pair<double, double>{tm, tp};  // reaches past the search
    return std::pair<double, double>{cross(tm, tm - step), cross(tp, tp + step)};
  }
  // Off the object: march in from the open jaws to the first sample inside.
  const auto in = [&](double dir) {
    double t = dir * reach;
    while (dir * t > 0) {
      const double v = f(t);
      if (v < 0) break;
      for (int k = skip(v); k > 0 && dir * t > 0; --k) t -= dir * step;
    }
    return t;
  };
  const double tp = in(1), tm = in(-1);
  if (tp <= 0 || tm >= 0) return std::nullopt;
  return std::pair<double, double>{cross(tm, tm - step), cross(tp, tp + step)};
}

}  // namespace grasp::refine
