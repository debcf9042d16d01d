#include <grasp/refine/height_map.h>

#include <algorithm>
#include <limits>
#include <random>
#include <tuple>

#include <opencv2/imgproc.hpp>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <grasp/sim/synth.h>
#include <grasp/refine/refiner.h>
#include "tests/synth_fixtures.h"

namespace grasp::refine {
namespace {

// A height map of a box on the table, seen from above and a little tilted.
std::unique_ptr<HeightMap> BoxMap() {
  sim::SynthScene s = test::CameraAboveTable(0.5, 0.1);
  s.objects.push_back(test::BoxOnTable(0.07, 0.02, 0.03, 0.6));
  s.seed = 3;
  const sim::RenderedScene r = sim::RenderScene(s, sim::SynthOptions{});
  RefineOptions opt;
  PreparedScene ps = PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, opt);
  return std::move(ps.map);
}

// The plain-double lookups evaluate the interpolant of ceres::BiCubicInterpolator (which the Jet lookups use):
// inside the map, on its border cells and beyond it (clamped).
TEST(HeightMap, PlainLookupsEqualCeresBicubic) {
  const auto map = BoxMap();
  const HeightMap& m = *map;
  const HeightMap::Grid1 hg(m.height.data(), 0, m.rows, 0, m.cols), sg(m.sdf.data(), 0, m.rows, 0, m.cols);
  const HeightMap::Grid2 gg(m.sdf_grad.data(), 0, m.rows, 0, m.cols);
  const ceres::BiCubicInterpolator<HeightMap::Grid1> hi(hg), si(sg);
  const ceres::BiCubicInterpolator<HeightMap::Grid2> gi(gg);
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> rr(-3, m.rows + 2), cc(-3, m.cols + 2);
  // Half the samples around the object (its deepest cell), half anywhere.
  const size_t deepest = std::min_element(m.sdf.begin(), m.sdf.end()) - m.sdf.begin();
  const double r0 = static_cast<double>(deepest / m.cols), c0 = static_cast<double>(deepest % m.cols);
  std::uniform_real_distribution<double> near_r(r0 - 60, r0 + 60), near_c(c0 - 60, c0 + 60);
  int on_object = 0;
  for (int k = 0; k < 4000; ++k) {
    const double r = k % 2 ? rr(rng) : near_r(rng), c = k % 2 ? cc(rng) : near_c(rng);
    const double X = m.x0 + c * m.res, Y = m.y0 + r * m.res;
    double h, d, g[2];
    hi.Evaluate(r, c, &h);
    si.Evaluate(r, c, &d);
    gi.Evaluate(r, c, g);
    EXPECT_NEAR(m.Height(X, Y), h, 1e-12);
    EXPECT_NEAR(m.Sdf(X, Y), d, 1e-12);
    double gx, gy, d2, gx2, gy2;
    m.SdfGradient(X, Y, &gx, &gy);
    EXPECT_NEAR(gx, g[0], 1e-9);
    EXPECT_NEAR(gy, g[1], 1e-9);
    m.SdfAndGradient(X, Y, &d2, &gx2, &gy2);
    EXPECT_EQ(d2, m.Sdf(X, Y));
    EXPECT_EQ(gx2, gx);
    EXPECT_EQ(gy2, gy);
    on_object += d < 0;
  }
  EXPECT_GT(on_object, 100);  // the samples cover the object, its outline and the table
}

// Jets keep their derivatives through the Ceres interpolator; their values agree with the plain path.
TEST(HeightMap, JetLookupsAgreeWithPlainLookups) {
  const auto map = BoxMap();
  const HeightMap& m = *map;
  using J = ceres::Jet<double, 2>;
  const double X = m.x0 + m.cols / 2.0 * m.res + 0.0003, Y = m.y0 + m.rows / 2.0 * m.res - 0.0007;
  const J d = m.Sdf(J(X, 0), J(Y, 1));
  EXPECT_NEAR(d.a, m.Sdf(X, Y), 1e-12);
  const double e = 1e-7;
  EXPECT_NEAR(d.v[0], (m.Sdf(X + e, Y) - m.Sdf(X - e, Y)) / (2 * e), 1e-5);
  EXPECT_NEAR(d.v[1], (m.Sdf(X, Y + e) - m.Sdf(X, Y - e)) / (2 * e), 1e-5);
}

// A pixel larger than a cell (here 1.2 m away: about 2 mm a pixel, four cells of 0.5 mm) still covers the object's
// top: every cell of it holds the top's height. Points put only on their nearest cells left a lattice of empty
// cells there that the fill took for the table (holes through every object on real frames).
TEST(HeightMap, PixelsLargerThanCellsLeaveNoHolesInAnObjectsTop) {
  sim::SynthScene s = test::CameraAboveTable(1.2, 0.25);
  s.objects.push_back(test::BoxOnTable(0.08, 0.06, 0.04, 0.3));
  s.seed = 5;
  const sim::RenderedScene r = sim::RenderScene(s, sim::SynthOptions{});
  RefineOptions opt;
  opt.height_map.max_resolution_m = opt.height_map.resolution_m;  // keep 0.5 mm cells however large the pixels
  const PreparedScene ps = PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, opt);
  const HeightMap& m = *ps.map;
  ASSERT_DOUBLE_EQ(m.res, 0.0005);
  const Eigen::Isometry3d& box = s.objects[0].primitives[0].table_from_primitive;
  int cells = 0, low = 0;
  for (double a = -0.036; a <= 0.036; a += 0.0005)
    for (double b = -0.026; b <= 0.026; b += 0.0005) {
      const Eigen::Vector3d top_in_scene = box * Eigen::Vector3d(a, b, 0.02);
      const Eigen::Vector3d p = m.CameraToTable(s.table_from_camera.inverse() * top_in_scene);
      ++cells;
      low += m.HeightAt(p.x(), p.y()) < 0.02;  // a hole: the table's height (the sensor's noise here is a few mm)
    }
  EXPECT_GT(cells, 10000);
  EXPECT_EQ(low, 0) << "cells of the box's top at the table's height";
  // The cells follow the sensor when allowed: half a pixel's footprint at the table, at most 1 mm.
  const PreparedScene coarse = PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, RefineOptions{});
  EXPECT_GT(coarse.map->res, 0.0008);
  EXPECT_LE(coarse.map->res, 0.001);
}

}  // namespace

TEST(MinFilterSquare, EqualsOpenCvErosionWithAnInfiniteBorder) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  for (const auto& [rows, cols, radius] : std::vector<std::tuple<int, int, int>>{
           {1, 1, 0}, {1, 7, 2}, {9, 1, 3}, {40, 53, 5}, {31, 20, 32}, {120, 97, 32}}) {
    cv::Mat a(rows, cols, CV_32F);
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x)
        a.at<float>(y, x) = u(rng) > 0.7f ? std::numeric_limits<float>::infinity() : u(rng);
    cv::Mat want;
    const int k = 2 * radius + 1;
    cv::erode(a, want, cv::getStructuringElement(cv::MORPH_RECT, {k, k}), {-1, -1}, 1, cv::BORDER_CONSTANT,
              cv::Scalar(std::numeric_limits<float>::infinity()));
    const cv::Mat got = MinFilterSquare(a, radius);
    ASSERT_EQ(got.size(), a.size());
    for (int y = 0; y < rows; ++y)
      for (int x = 0; x < cols; ++x)
        ASSERT_EQ(got.at<float>(y, x), want.at<float>(y, x))
            << rows << "x" << cols << " r " << radius << " at " << x << "," << y;
  }
}

}  // namespace grasp::refine
