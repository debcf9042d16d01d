// An orthographic height map of the scene over the table plane, in metres, and the object boundary's signed
// distance field: the refiner's view of the world. Working on the table, not in the image, removes perspective
// and camera tilt: a parallel-jaw gripper approaching along the table's normal sees exactly this map.
//
// Table frame: z along the plane's normal (towards the camera), origin at the foot of the camera centre on the
// plane, x along the camera's x projected onto the plane. Cell (row r, col c) has its centre at
// X = x0 + c * res, Y = y0 + r * res.
//
// Each depth pixel's point covers the cells within half its footprint, keeping the highest. Gaps between pixels take the median of
// their observed neighbours; wider unobserved regions (the table behind a tall object's top edge) take the lowest
// of their observed neighbours: objects are taken to have vertical walls, so their outline is their top face's.
// The signed distance field is smoothed by a Gaussian of about 1 mm so that its gradient is the outline's normal.
#pragma once

#include <algorithm>
#include <cmath>
#include <memory>
#include <type_traits>
#include <vector>

#include <Eigen/Geometry>
#include <ceres/cubic_interpolation.h>
#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/refine/depth_geometry.h>

namespace grasp::refine {

struct HeightMapOptions {
  // Cells of `pixel_fraction` of the median pixel's footprint at the table, within [resolution_m,
  // max_resolution_m]: finer than the sensor resolves costs time and measures nothing (a PrimeSense at 0.7 m: 1.3 mm
  // a pixel across the ray, more along an oblique table, cells of 0.67 mm and up; a camera 0.5 m above a Dobot's
  // table: 0.5 mm).
  double resolution_m = 0.0005;
  double max_resolution_m = 0.001;
  double pixel_fraction = 0.5;
  double object_min_height_m = 0.003;  // cells higher than max(this, 4 sigma of the table fit) are object
  double max_extent_m = 0.8;           // the map covers at most this square around the camera's foot
  void Check() const;
};

class HeightMap {
 public:
  using Grid1 = ceres::Grid2D<double, 1>;
  using Grid2 = ceres::Grid2D<double, 2>;

  int rows = 0, cols = 0;
  double res = 0, x0 = 0, y0 = 0;
  double object_threshold_m = 0;
  Eigen::Isometry3d camera_from_table = Eigen::Isometry3d::Identity();
  std::vector<double> height;    // rows x cols, metres above the table
  std::vector<double> sdf;       // signed distance to the object boundary, metres: > 0 outside, < 0 inside
  std::vector<double> sdf_grad;  // interleaved (d/dX, d/dY) of sdf: the outward boundary normal near the boundary

  // Continuous grid coordinates of a table point.
  template <typename T>
  void ToGrid(const T& X, const T& Y, T* r, T* c) const {
    *c = (X - x0) / res;
    *r = (Y - y0) / res;
  }
  // Lookups. Jets (autodiff) go through ceres::BiCubicInterpolator; plain doubles (the derivative-free global
  // step, outline marching, quality reports, Ceres' cost-only evaluations) through PlainBicubic below, the same
  // interpolant evaluated in one pass without the derivatives Ceres computes alongside.
  template <typename T>
  T Height(const T& X, const T& Y) const {
    T r, c, f;
    ToGrid(X, Y, &r, &c);
    if constexpr (std::is_same_v<T, double>)
      PlainBicubic<1>(height.data(), r, c, &f);
    else
      height_interp_->Evaluate(r, c, &f);
    return f;
  }
  template <typename T>
  T Sdf(const T& X, const T& Y) const {
    T r, c, f;
    ToGrid(X, Y, &r, &c);
    if constexpr (std::is_same_v<T, double>)
      PlainBicubic<1>(sdf.data(), r, c, &f);
    else
      sdf_interp_->Evaluate(r, c, &f);
    return f;
  }
  template <typename T>
  void SdfGradient(const T& X, const T& Y, T* gx, T* gy) const {
    T r, c, f[2];
    ToGrid(X, Y, &r, &c);
    if constexpr (std::is_same_v<T, double>)
      PlainBicubic<2>(sdf_grad.data(), r, c, f);
    else
      grad_interp_->Evaluate(r, c, f);
    *gx = f[0];
    *gy = f[1];
  }

  // The bicubic interpolant of ceres::BiCubicInterpolator over a row-major grid of N interleaved channels: Ceres'
  // cubic Hermite (Catmull-Rom) spline along the rows, then along the column, borders clamped. A Catmull-Rom
  // spline through p0..p3 at x in [0, 1) is sum_k w_k(x) p_k with
  //   w0 = (-x^3 + 2x^2 - x) / 2,  w1 = (3x^3 - 5x^2 + 2) / 2,  w2 = (-3x^3 + 4x^2 + x) / 2,  w3 = (x^3 - x^2) / 2,
  // so the 4 x 4 patch is weighted by wr_i wc_j; equal to Ceres' value up to rounding (height_map_test checks).
  template <int N>
  void PlainBicubic(const double* data, double r, double c, double* f) const {
    ApplyStencil<N>(data, Stencil(r, c), f);
  }
  // Where a bicubic lookup at (r, c) reads and with which weights; shared by grids of the same size.
  struct BicubicStencil {
    double wr[4], wc[4];
    size_t row[4];  // cell index of each row's start
    int col[4];
  };
  BicubicStencil Stencil(double r, double c) const {
    BicubicStencil s;
    const double rf = std::floor(r), cf = std::floor(c);
    CatmullRomWeights(r - rf, s.wr);
    CatmullRomWeights(c - cf, s.wc);
    const int row = static_cast<int>(rf), col = static_cast<int>(cf);
    for (int k = 0; k < 4; ++k) {
      s.row[k] = static_cast<size_t>(std::clamp(row - 1 + k, 0, rows - 1)) * cols;
      s.col[k] = std::clamp(col - 1 + k, 0, cols - 1);
    }
    return s;
  }
  template <int N>
  static void ApplyStencil(const double* data, const BicubicStencil& s, double* f) {
    for (int n = 0; n < N; ++n) f[n] = 0;
    for (int i = 0; i < 4; ++i) {
      const double* line = data + s.row[i] * N;
      for (int n = 0; n < N; ++n)
        f[n] += s.wr[i] * (s.wc[0] * line[N * s.col[0] + n] + s.wc[1] * line[N * s.col[1] + n] +
                           s.wc[2] * line[N * s.col[2] + n] + s.wc[3] * line[N * s.col[3] + n]);
    }
  }
  static void CatmullRomWeights(double x, double* w) {
    const double x2 = x * x, x3 = x2 * x;
    w[0] = 0.5 * (-x3 + 2 * x2 - x);
    w[1] = 0.5 * (3 * x3 - 5 * x2 + 2);
    w[2] = 0.5 * (-3 * x3 + 4 * x2 + x);
    w[3] = 0.5 * (x3 - x2);
  }

  // Sdf and SdfGradient at one point (for plain doubles one stencil serves both grids).
  template <typename T>
  void SdfAndGradient(const T& X, const T& Y, T* d, T* gx, T* gy) const {
    if constexpr (std::is_same_v<T, double>) {
      double r, c, g[2];
      ToGrid(X, Y, &r, &c);
      const BicubicStencil s = Stencil(r, c);
      ApplyStencil<1>(sdf.data(), s, d);
      ApplyStencil<2>(sdf_grad.data(), s, g);
      *gx = g[0];
      *gy = g[1];
    } else {
      *d = Sdf(X, Y);
      SdfGradient(X, Y, gx, gy);
    }
  }
  bool Contains(double X, double Y, double margin_m = 0) const;
  // Nearest-cell height (no interpolation), 0 outside the map.
  double HeightAt(double X, double Y) const;

  Eigen::Vector3d TableToCamera(const Eigen::Vector3d& p_in_table) const { return camera_from_table * p_in_table; }
  Eigen::Vector3d CameraToTable(const Eigen::Vector3d& p_in_camera) const {
    return camera_from_table.inverse() * p_in_camera;
  }

  void BuildInterpolators();

 private:
  std::unique_ptr<Grid1> height_grid_, sdf_grid_;
  std::unique_ptr<Grid2> grad_grid_;
  std::unique_ptr<ceres::BiCubicInterpolator<Grid1>> height_interp_, sdf_interp_;
  std::unique_ptr<ceres::BiCubicInterpolator<Grid2>> grad_interp_;
};

// The table frame for a fitted plane (see the header comment).
Eigen::Isometry3d CameraFromTable(const Plane& table);

// The minimum over the (2 radius + 1)-square around each cell of a CV_32F image, cells beyond the image counting as
// +inf: what cv::erode does with a square kernel and a constant +inf border, in three comparisons per cell at any
// radius (cv::erode's cost grows with the kernel). Rows and columns in parallel.
cv::Mat MinFilterSquare(const cv::Mat& src, int radius);

// Builds the map from a z-depth image whose holes are filled (FillHoles). `table_sigma_m` is the table fit's noise.
std::unique_ptr<HeightMap> BuildHeightMap(const cv::Mat& z_depth_filled, const Intrinsics& K, const Plane& table,
                                          double table_sigma_m, const HeightMapOptions& opt = {});

}  // namespace grasp::refine
