#include <grasp/refine/height_map.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>

namespace grasp::refine {

void HeightMapOptions::Check() const {
  if (!(resolution_m > 0 && resolution_m < 0.01)) throw InputError("height map: resolution_m must be in (0, 0.01)");
  if (!(max_resolution_m >= resolution_m && max_resolution_m < 0.01))
    throw InputError("height map: max_resolution_m must be in [resolution_m, 0.01)");
  if (!(pixel_fraction > 0 && pixel_fraction <= 4)) throw InputError("height map: pixel_fraction must be in (0, 4]");
  if (!(object_min_height_m > 0)) throw InputError("height map: object_min_height_m must be positive");
  if (!(max_extent_m > 0.05)) throw InputError("height map: max_extent_m must exceed 0.05");
}

Eigen::Isometry3d CameraFromTable(const Plane& table) {
  const Eigen::Vector3d z = table.normal.normalized();
  // Origin: the foot of the camera centre (0, 0, 0) on the plane.
  const Eigen::Vector3d origin = -table.offset_m * z;
  Eigen::Vector3d x = Eigen::Vector3d::UnitX() - z * z.x();
  if (x.norm() < 1e-6) x = Eigen::Vector3d::UnitY() - z * z.y();
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = x;
  T.linear().col(1) = y;
  T.linear().col(2) = z;
  T.translation() = origin;
  return T;
}

bool HeightMap::Contains(double X, double Y, double margin) const {
  return X >= x0 + margin && Y >= y0 + margin && X <= x0 + (cols - 1) * res - margin &&
         Y <= y0 + (rows - 1) * res - margin;
}

double HeightMap::HeightAt(double X, double Y) const {
  const int c = static_cast<int>(std::lround((X - x0) / res)), r = static_cast<int>(std::lround((Y - y0) / res));
  if (r < 0 || c < 0 || r >= rows || c >= cols) return 0;
  return height[static_cast<size_t>(r) * cols + c];
}

void HeightMap::BuildInterpolators() {
  height_grid_ = std::make_unique<Grid1>(height.data(), 0, rows, 0, cols);
  sdf_grid_ = std::make_unique<Grid1>(sdf.data(), 0, rows, 0, cols);
  grad_grid_ = std::make_unique<Grid2>(sdf_grad.data(), 0, rows, 0, cols);
  height_interp_ = std::make_unique<ceres::BiCubicInterpolator<Grid1>>(*height_grid_);
  sdf_interp_ = std::make_unique<ceres::BiCubicInterpolator<Grid1>>(*sdf_grid_);
  grad_interp_ = std::make_unique<ceres::BiCubicInterpolator<Grid2>>(*grad_grid_);
}

namespace {
// One line of a running minimum over [i - r, i + r] (values beyond the ends are +inf), van Herk / Gil-Werman: the
// line cut into blocks of 2r + 1, each block's prefix and suffix minima, the window's minimum the smaller of the
// suffix minimum at its left end and the prefix minimum at its right end; three comparisons per value.
void RunningMin(const float* in, int n, int stride, int r, float* out, int out_stride, std::vector<float>& pre,
                std::vector<float>& suf) {
  const int k = 2 * r + 1;
  const int padded = ((n + 2 * r + k - 1) / k) * k;  // r infinities before, the rest after
  pre.resize(padded);
  suf.resize(padded);
  const float inf = std::numeric_limits<float>::infinity();
  const auto at = [&](int j) { return j >= r && j < r + n ? in[static_cast<size_t>(j - r) * stride] : inf; };
  for (int b = 0; b < padded; b += k) {
    pre[b] = at(b);
    for (int j = b + 1; j < b + k; ++j) pre[j] = std::min(pre[j - 1], at(j));
    suf[b + k - 1] = at(b + k - 1);
    for (int j = b + k - 2; j >= b; --j) suf[j] = std::min(suf[j + 1], at(j));
  }
  for (int i = 0; i < n; ++i) out[static_cast<size_t>(i) * out_stride] = std::min(suf[i], pre[i + 2 * r]);
}
}  // namespace

cv::Mat MinFilterSquare(const cv::Mat& src, int radius) {
  CV_Assert(src.type() == CV_32F && radius >= 0);
  cv::Mat rows_done(src.size(), CV_32F), out(src.size(), CV_32F);
  cv::parallel_for_(cv::Range(0, src.rows), [&](const cv::Range& range) {
    std::vector<float> pre, suf;
    for (int y = range.start; y < range.end; ++y)
      RunningMin(src.ptr<float>(y), src.cols, 1, radius, rows_done.ptr<float>(y), 1, pre, suf);
  });
  const int stride = static_cast<int>(rows_done.step1());
  cv::parallel_for_(cv::Range(0, src.cols), [&](const cv::Range& range) {
    std::vector<float> pre, suf;
    for (int x = range.start; x < range.end; ++x)
      RunningMin(rows_done.ptr<float>(0) + x, src.rows, stride, radius, out.ptr<float>(0) + x, stride, pre, suf);
  });
  return out;
}

std::unique_ptr<HeightMap> BuildHeightMap(const cv::Mat& z, const Intrinsics& K, const Plane& table,
                                          double table_sigma_m, const HeightMapOptions& opt) {
  opt.Check();
  CV_Assert(z.type() == CV_32F);
  auto map = std::make_unique<HeightMap>();
  HeightMap& m = *map;
  m.camera_from_table = CameraFromTable(table);
  const Eigen::Isometry3d table_from_camera = m.camera_from_table.inverse();
  // Table points of every pixel, and the extent they cover.
  std::vector<Eigen::Vector3d> pts(z.total());
  std::vector<float> footprint(z.total(), 0.f);
  // The map covers at most max_extent_m around the view's middle (the table point seen at the image centre; a
  // tilted camera's foot can be far from what it looks at).
  const float zc = z.at<float>(z.rows / 2, z.cols / 2);
  const Eigen::Vector3d mid = table_from_camera * K.BackProject(z.cols / 2.0, z.rows / 2.0, zc > 0 ? zc : 1.0);
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  const double half = opt.max_extent_m / 2;
  for (int v = 0; v < z.rows; ++v)
    for (int u = 0; u < z.cols; ++u) {
      const float d = z.at<float>(v, u);
      if (d <= 0) continue;
      const Eigen::Vector3d p = table_from_camera * K.BackProject(u, v, d);
      if (std::fabs(p.x() - mid.x()) > half || std::fabs(p.y() - mid.y()) > half) continue;
      const size_t i = static_cast<size_t>(v) * z.cols + u;
      pts[i] = p;
      // The pixel's size on a surface parallel to the table: its size across the ray (z / f) over the cosine
      // between the ray and the table's normal (an oblique view stretches pixels along the table).
      const Eigen::Vector3d ray = (p - table_from_camera.translation()).normalized();
      footprint[i] = static_cast<float>(d / std::min(K.fx, K.fy) / std::max(0.3, std::fabs(ray.z())));
      xmin = std::min(xmin, p.x());
      xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    }
  if (!(xmax > xmin && ymax > ymin)) throw InputError("height map: no valid depth on the table");
  {
    std::vector<float> fp;
    for (size_t i = 0; i < footprint.size(); i += 7)
      if (footprint[i] > 0) fp.push_back(footprint[i]);
    double median = 0;
    if (!fp.empty()) {
      std::nth_element(fp.begin(), fp.begin() + fp.size() / 2, fp.end());
      median = fp[fp.size() / 2];
    }
    m.res = std::clamp(opt.pixel_fraction * median, opt.resolution_m, opt.max_resolution_m);
  }
  m.x0 = xmin;
  m.y0 = ymin;
  m.cols = static_cast<int>(std::ceil((xmax - xmin) / m.res)) + 1;
  m.rows = static_cast<int>(std::ceil((ymax - ymin) / m.res)) + 1;
  const double kEmpty = -std::numeric_limits<double>::infinity();
  constexpr double kCover = 0.5;        // of the footprint: the radius a pixel's point covers
  constexpr double kMaxCoverCells = 8;  // at most (a far, oblique pixel)
  m.height.assign(static_cast<size_t>(m.rows) * m.cols, kEmpty);
  // Each cell takes the height of the nearest pixel's point within half a footprint (the pixel's size on the
  // surface): a Voronoi rasterisation, whose boundaries lie halfway between neighbouring pixels, so an object's edge
  // is where the pixels say; on the side where the table is hidden (the shadow behind a tall object) the top reaches
  // half a pixel beyond its last pixel, no further. Covering the footprint matters where a pixel is larger than a
  // cell: a PrimeSense at 0.7 m sees 1.3 mm per pixel, 2.7 cells of 0.5 mm, and points put only on their nearest
  // cells left a lattice of unobserved cells inside every object's top, which the fill below took for the table
  // behind it (holes of table height through the objects: no clearance and no face for the refiner on real
  // frames). The lattice's corners beyond half a footprint are the sampling gaps filled next. Ties go to the
  // higher point.
  std::vector<float> best_d2(m.height.size(), std::numeric_limits<float>::infinity());
  for (size_t i = 0; i < pts.size(); ++i) {
    if (footprint[i] <= 0) continue;
    const Eigen::Vector3d& p = pts[i];
    const double r0 = (p.y() - m.y0) / m.res, c0 = (p.x() - m.x0) / m.res;
    const double reach = std::max(0.5, std::min(kMaxCoverCells, kCover * footprint[i] / m.res));  // in cells
    const int rl = std::max(0, static_cast<int>(std::ceil(r0 - reach))),
              rh = std::min(m.rows - 1, static_cast<int>(std::floor(r0 + reach)));
    const int cl = std::max(0, static_cast<int>(std::ceil(c0 - reach))),
              ch = std::min(m.cols - 1, static_cast<int>(std::floor(c0 + reach)));
    const double reach2 = reach * reach;
    for (int r = rl; r <= rh; ++r)
      for (int c = cl; c <= ch; ++c) {
        const float d2 = static_cast<float>((r - r0) * (r - r0) + (c - c0) * (c - c0));
        if (d2 > reach2) continue;
        const size_t k = static_cast<size_t>(r) * m.cols + c;
        double& h = m.height[k];
        if (d2 < best_d2[k] || (d2 == best_d2[k] && p.z() > h)) {
          best_d2[k] = d2;
          h = p.z();
        }
      }
    if (rl > rh || cl > ch) {  // no cell centre within reach (the map's border): the nearest cell
      const size_t k = static_cast<size_t>(std::clamp(static_cast<int>(std::lround(r0)), 0, m.rows - 1)) * m.cols +
                       std::clamp(static_cast<int>(std::lround(c0)), 0, m.cols - 1);
      if (m.height[k] == kEmpty) m.height[k] = p.z();
    }
  }
  // Sampling gaps (cells between pixels' points, most of their neighbours observed): the median of the observed
  // neighbours, which keeps an edge where it is.
  // Only the cells left empty are visited; each pass reads the state the previous one left.
  std::vector<size_t> empty;
  for (int r = 1; r + 1 < m.rows; ++r)
    for (int c = 1; c + 1 < m.cols; ++c) {
      const size_t i = static_cast<size_t>(r) * m.cols + c;
      if (m.height[i] == kEmpty) empty.push_back(i);
    }
  for (int pass = 0; pass < 2 && !empty.empty(); ++pass) {
    std::vector<double> fill(empty.size(), kEmpty);
    cv::parallel_for_(cv::Range(0, static_cast<int>(empty.size())), [&](const cv::Range& range) {
      for (int k = range.start; k < range.end; ++k) {
        const size_t i = empty[k];
        double v[8];
        int n = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) {
            if (dr == 0 && dc == 0) continue;
            const double h = m.height[i + dr * m.cols + dc];
            if (h != kEmpty) v[n++] = h;
          }
        if (n < 4) continue;
        std::nth_element(v, v + n / 2, v + n);
        fill[k] = v[n / 2];
      }
    });
    size_t kept = 0;
    for (size_t k = 0; k < empty.size(); ++k) {
      if (fill[k] != kEmpty)
        m.height[empty[k]] = fill[k];
      else
        empty[kept++] = empty[k];
    }
    empty.resize(kept);
  }
  // Unobserved regions (the table behind a tall object's top edge): the lowest observed height within
  // kFillRadiusCells, a grey erosion restricted to them. Objects are taken to have vertical walls, so the hidden
  // strip is table; a front grown from the object side would move the wall into it.
  constexpr int kFillRadiusCells = 32;
  bool any_empty = false;
  int r_lo = m.rows, r_hi = -1, c_lo = m.cols, c_hi = -1;
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c)
      if (m.height[static_cast<size_t>(r) * m.cols + c] == kEmpty) {
        any_empty = true;
        r_lo = std::min(r_lo, r);
        r_hi = std::max(r_hi, r);
        c_lo = std::min(c_lo, c);
        c_hi = std::max(c_hi, c);
      }
  if (any_empty) {  // over the empty cells' box grown by the radius: the same minima, fewer cells
    const int r0 = std::max(0, r_lo - kFillRadiusCells), r1 = std::min(m.rows - 1, r_hi + kFillRadiusCells);
    const int c0 = std::max(0, c_lo - kFillRadiusCells), c1 = std::min(m.cols - 1, c_hi + kFillRadiusCells);
    cv::Mat h(r1 - r0 + 1, c1 - c0 + 1, CV_32F);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        const double v = m.height[static_cast<size_t>(r) * m.cols + c];
        h.at<float>(r - r0, c - c0) = v == kEmpty ? std::numeric_limits<float>::infinity() : static_cast<float>(v);
      }
    const cv::Mat lowest = MinFilterSquare(h, kFillRadiusCells);
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) {
        double& v = m.height[static_cast<size_t>(r) * m.cols + c];
        const float lo = lowest.at<float>(r - r0, c - c0);
        if (v == kEmpty && std::isfinite(lo)) v = lo;
      }
  }
  for (double& h : m.height)
    if (h == kEmpty) h = 0;
  // Object mask and its signed distance field (cell centres: the boundary lies half a cell from each side).
  m.object_threshold_m = std::max(opt.object_min_height_m, 4 * table_sigma_m);
  cv::Mat inside(m.rows, m.cols, CV_8U), outside(m.rows, m.cols, CV_8U);
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const bool obj = m.height[static_cast<size_t>(r) * m.cols + c] > m.object_threshold_m;
      inside.at<uchar>(r, c) = obj ? 255 : 0;
      outside.at<uchar>(r, c) = obj ? 0 : 255;
    }
  cv::Mat d_out, d_in;  // the two exact transforms are independent: one per thread
  cv::parallel_for_(cv::Range(0, 2), [&](const cv::Range& which) {
    for (int k = which.start; k < which.end; ++k) {
      if (k == 0) cv::distanceTransform(outside, d_out, cv::DIST_L2, cv::DIST_MASK_PRECISE);  // outside: to the object
      if (k == 1) cv::distanceTransform(inside, d_in, cv::DIST_L2, cv::DIST_MASK_PRECISE);    // inside: to the outside
    }
  });
  m.sdf.resize(m.height.size());
  for (int r = 0; r < m.rows; ++r)
    for (int c = 0; c < m.cols; ++c) {
      const float o = d_out.at<float>(r, c), in = d_in.at<float>(r, c);
      m.sdf[static_cast<size_t>(r) * m.cols + c] = (o > 0 ? (o - 0.5) : -(in - 0.5)) * m.res;
    }
  // The distance field of a pixelated outline has staircase ripples whose gradients point along the grid; a
  // Gaussian of about a millimetre removes them and leaves the field linear near straight walls.
  {
    cv::Mat f(m.rows, m.cols, CV_64F, m.sdf.data());
    const double sigma_cells = std::max(1.0, 0.001 / m.res);
    const int k = 2 * static_cast<int>(std::ceil(3 * sigma_cells)) + 1;
    cv::GaussianBlur(f, f, cv::Size(k, k), sigma_cells, sigma_cells, cv::BORDER_REPLICATE);
  }
  // Central differences of the SDF: the boundary's outward normal (unit length near the boundary).
  m.sdf_grad.assign(2 * m.height.size(), 0.0);
  const double inv2 = 1 / (2 * m.res);
  cv::parallel_for_(cv::Range(1, std::max(1, m.rows - 1)), [&](const cv::Range& rows) {
    for (int r = rows.start; r < rows.end; ++r) {
      const double* f = m.sdf.data() + static_cast<size_t>(r) * m.cols;
      double* g = m.sdf_grad.data() + 2 * static_cast<size_t>(r) * m.cols;
      for (int c = 1; c + 1 < m.cols; ++c) {
        g[2 * c] = (f[c + 1] - f[c - 1]) * inv2;
        g[2 * c + 1] = (f[c + m.cols] - f[c - m.cols]) * inv2;
      }
    }
  });
  m.BuildInterpolators();
  return map;
}

}  // namespace grasp::refine
