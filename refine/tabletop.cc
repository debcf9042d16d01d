#include <grasp/refine/tabletop.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp::refine {

void TabletopOptions::Check() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0) || !std::isfinite(v)) throw InputError(std::string("tabletop option ") + name + " must be positive");
  };
  positive(min_height_m, "min_height_m");
  positive(max_height_m, "max_height_m");
  positive(table_band_m, "table_band_m");
  positive(min_footprint_m2, "min_footprint_m2");
  positive(ring_m, "ring_m");
  positive(max_slope, "max_slope");
  if (!(max_height_m > min_height_m)) throw InputError("tabletop option max_height_m must exceed min_height_m");
  if (!(min_ring_support >= 0 && min_ring_support <= 1))
    throw InputError("tabletop option min_ring_support must lie in [0, 1]");
  if (border_px < 0) throw InputError("tabletop option border_px must not be negative");
}

int TabletopSegmentation::LabelAt(double x, double y) const {
  if (!std::isfinite(x) || !std::isfinite(y)) return 0;
  const long u = std::lround(x), v = std::lround(y);
  if (u < 0 || v < 0 || u >= labels.cols || v >= labels.rows) return 0;
  return labels.at<int>(static_cast<int>(v), static_cast<int>(u));
}

std::string TabletopSegmentation::Summary() const {
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "%zu objects on the table (dropped: %d small, %d at the image border, %d off the table, %d too tall)",
                objects.size(), dropped_small, dropped_border, dropped_off_table, dropped_tall);
  return buf;
}

TabletopSegmentation SegmentTabletop(const cv::Mat& height_m, const cv::Mat& valid, const Intrinsics& K,
                                     const Plane& table, const TabletopOptions& opt) {
  opt.Check();
  CV_Assert(height_m.type() == CV_32F && valid.type() == CV_8U && height_m.size() == valid.size());
  TabletopSegmentation out;
  out.labels = cv::Mat::zeros(height_m.size(), CV_32S);
  // The table's distance along the optical axis sets the pixel scale of the metric options.
  const double nz = std::abs(table.normal.z());
  const double distance = nz > 0.2 ? std::abs(table.offset_m) / nz : 0;
  if (!(distance > 0)) return out;  // a plane seen edge-on: no tabletop to segment
  out.px_per_m = 0.5 * (K.fx + K.fy) / distance;
  const double min_pixels = opt.min_footprint_m2 * out.px_per_m * out.px_per_m;
  const int ring_px = std::max(1, static_cast<int>(std::lround(opt.ring_m * out.px_per_m)));

  const cv::Mat above_all = (height_m > opt.min_height_m) & (valid > 0);
  cv::Mat above = above_all.clone();
  // Cut where the surface is steep (an object's sides, a jump from one object to another), over a 3-pixel baseline
  // so that sensor noise between neighbours is not read as a slope.
  const int base = 3;
  const float max_rise = static_cast<float>(opt.max_slope * base / out.px_per_m);
  for (int v = 0; v < height_m.rows; ++v)
    for (int u = 0; u < height_m.cols; ++u) {
      const float h = height_m.at<float>(v, u);
      if (u + base < height_m.cols && std::abs(height_m.at<float>(v, u + base) - h) > max_rise)
        for (int k = 0; k <= base; ++k) above.at<uchar>(v, u + k) = 0;
      if (v + base < height_m.rows && std::abs(height_m.at<float>(v + base, u) - h) > max_rise)
        for (int k = 0; k <= base; ++k) above.at<uchar>(v + k, u) = 0;
    }
  cv::morphologyEx(above, above, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {3, 3}));
  const cv::Mat table_px = (cv::abs(height_m) < opt.table_band_m) & (valid > 0);
  const cv::Mat below_px = (height_m < -opt.table_band_m) & (valid > 0);

  cv::Mat comp, stats, centroids;
  const int n = cv::connectedComponentsWithStats(above, comp, stats, centroids, 8, CV_32S);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * ring_px + 1, 2 * ring_px + 1});
  int next = 1;
  for (int c = 1; c < n; ++c) {
    const int x = stats.at<int>(c, cv::CC_STAT_LEFT), y = stats.at<int>(c, cv::CC_STAT_TOP);
    const int w = stats.at<int>(c, cv::CC_STAT_WIDTH), h = stats.at<int>(c, cv::CC_STAT_HEIGHT);
    const int area = stats.at<int>(c, cv::CC_STAT_AREA);
    if (area < min_pixels) {
      ++out.dropped_small;
      continue;
    }
    if (x <= opt.border_px || y <= opt.border_px || x + w >= height_m.cols - opt.border_px ||
        y + h >= height_m.rows - opt.border_px) {
      ++out.dropped_border;
      continue;
    }
    // Work in the component's box grown by the ring.
    const cv::Rect box = cv::Rect(x - ring_px, y - ring_px, w + 2 * ring_px, h + 2 * ring_px) &
                         cv::Rect(0, 0, height_m.cols, height_m.rows);
    const cv::Mat mine = comp(box) == c;
    cv::Mat ring;
    cv::dilate(mine, ring, kernel);
    ring &= ~mine;
    const int ring_table = cv::countNonZero(ring & table_px(box));
    const int ring_object = cv::countNonZero(ring & above_all(box));
    const int ring_below = cv::countNonZero(ring & below_px(box));
    const int ring_valid = ring_table + ring_object + ring_below;
    if (ring_valid > 0 && (ring_table + ring_object) < opt.min_ring_support * ring_valid) {
      ++out.dropped_off_table;
      continue;
    }
    double top = 0;
    cv::minMaxLoc(height_m(box), nullptr, &top, nullptr, nullptr, mine);
    if (top > opt.max_height_m) {
      ++out.dropped_tall;
      continue;
    }
    TabletopObject o;
    o.label = next++;
    o.pixels = area;
    o.box = cv::Rect(x, y, w, h);
    o.centroid_px = {centroids.at<double>(c, 0), centroids.at<double>(c, 1)};
    o.max_height_m = top;
    out.labels(box).setTo(o.label, mine);
    out.objects.push_back(o);
  }
  // Give the cut pixels back to the object beside them (the cut only separates; it should not shrink outlines).
  for (int round = 0; round <= base; ++round) {
    const cv::Mat prev = out.labels.clone();
    for (int v = 0; v < prev.rows; ++v)
      for (int u = 0; u < prev.cols; ++u) {
        if (prev.at<int>(v, u) != 0 || !above_all.at<uchar>(v, u)) continue;
        int l = 0;
        if (u > 0) l = std::max(l, prev.at<int>(v, u - 1));
        if (u + 1 < prev.cols) l = std::max(l, prev.at<int>(v, u + 1));
        if (v > 0) l = std::max(l, prev.at<int>(v - 1, u));
        if (v + 1 < prev.rows) l = std::max(l, prev.at<int>(v + 1, u));
        out.labels.at<int>(v, u) = l;
      }
  }
  for (TabletopObject& o : out.objects) {
    const cv::Mat m = out.labels == o.label;
    o.pixels = cv::countNonZero(m);
    o.box = cv::boundingRect(m);
  }
  std::sort(out.objects.begin(), out.objects.end(),
            [](const TabletopObject& a, const TabletopObject& b) { return a.pixels > b.pixels; });
  return out;
}

}  // namespace grasp::refine

namespace grasp::refine {

std::vector<GraspRect> FootprintProposals(const TabletopSegmentation& seg, const TabletopObject& object,
                                          double margin_px, double max_width_px) {
  std::vector<GraspRect> out;
  if (object.pixels < 3 || seg.labels.empty()) return out;
  const cv::Rect box = object.box & cv::Rect(0, 0, seg.labels.cols, seg.labels.rows);
  const cv::Mat mask = seg.labels(box) == object.label;
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 < 3) return out;
  const double cx = box.x + m.m10 / m.m00, cy = box.y + m.m01 / m.m00;
  // The major axis's angle in image coordinates (y down), from the central second moments.
  const double major = 0.5 * std::atan2(2 * m.mu11, m.mu20 - m.mu02);
  // The footprint's extent along a direction (dx, dy) through the centroid: its pixels' projections, end to end.
  const auto extent = [&](double dx, double dy) {
    double lo = 1e9, hi = -1e9;
    for (int y = 0; y < mask.rows; ++y)
      for (int x = 0; x < mask.cols; ++x)
        if (mask.at<uchar>(y, x)) {
          const double t = (box.x + x - cx) * dx + (box.y + y - cy) * dy;
          lo = std::min(lo, t);
          hi = std::max(hi, t);
        }
    return hi - lo + 1;
  };
  const auto rect = [&](double image_angle, double width) {
    GraspRect r;
    r.x = cx;
    r.y = cy;
    r.theta = WrapAngle(-image_angle);  // theta counter-clockwise with y up: the image angle negated
    r.w = width + 2 * margin_px;
    r.h = std::max(8.0, 0.5 * r.w);
    r.score = 0;
    return r;
  };
  const double minor = major + kPi / 2;
  double across = 0;
  for (double turn : {0.0, kPi / 6, -kPi / 6}) {
    const double a = minor + turn;
    const double width = extent(std::cos(a), std::sin(a));
    if (turn == 0) across = width;
    out.push_back(rect(a, width));
  }
  const double along = extent(std::cos(major), std::sin(major));
  if (along <= max_width_px && along > across) out.push_back(rect(major, along));
  return out;
}

}  // namespace grasp::refine
