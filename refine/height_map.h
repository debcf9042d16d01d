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

#include <memory>
#include <vector>

#include <Eigen/Geometry>
#include <ceres/cubic_interpolation.h>
#include <opencv2/core.hpp>

#include "detect/camera.h"
#include "refine/depth_geometry.h"

namespace grasp::refine {

struct HeightMapOptions {
  double resolution_m = 0.0005;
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
  template <typename T>
  T Height(const T& X, const T& Y) const {
    T r, c, f;
    ToGrid(X, Y, &r, &c);
    height_interp_->Evaluate(r, c, &f);
    return f;
  }
  template <typename T>
  T Sdf(const T& X, const T& Y) const {
    T r, c, f;
    ToGrid(X, Y, &r, &c);
    sdf_interp_->Evaluate(r, c, &f);
    return f;
  }
  template <typename T>
  void SdfGradient(const T& X, const T& Y, T* gx, T* gy) const {
    T r, c, f[2];
    ToGrid(X, Y, &r, &c);
    grad_interp_->Evaluate(r, c, f);
    *gx = f[0];
    *gy = f[1];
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

// Builds the map from a z-depth image whose holes are filled (FillHoles). `table_sigma_m` is the table fit's noise.
std::unique_ptr<HeightMap> BuildHeightMap(const cv::Mat& z_depth_filled, const Intrinsics& K, const Plane& table,
                                          double table_sigma_m, const HeightMapOptions& opt = {});

}  // namespace grasp::refine
