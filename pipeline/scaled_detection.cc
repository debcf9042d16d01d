#include <grasp/pipeline/scaled_detection.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/detect/nms.h>
#include <grasp/detect/rgbd_encoding.h>
#include <grasp/refine/depth_geometry.h>

namespace grasp::pipeline {
namespace {

std::string Fmt(const char* f, double a, double b = 0, double c = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

}  // namespace

double TableDistanceAlongAxis(const cv::Mat& depth_m, const Intrinsics& K, std::string* how,
                              const refine::TablePlaneResult* known) {
  try {
    const refine::TablePlaneResult t = known ? *known : refine::FitTablePlane(depth_m, K);
    const Plane& p = t.plane;
    if (std::abs(p.normal.z()) > 0.2) {  // a plane seen at less than ~78 degrees from its normal
      const double z = -p.offset_m / p.normal.z();
      if (z > 0) {
        if (how) *how = Fmt("table plane %.3f m along the optical axis (%.0f %% inliers)", z, 100 * t.inlier_fraction);
        return z;
      }
    }
  } catch (const InputError&) {}
  const double z = MedianValidDepth(depth_m);
  if (how) *how = Fmt("no table plane: median valid depth %.3f m", z);
  return z;
}

DetectionScale FrameScale(const cv::Mat& depth_m, const Intrinsics& K, const refine::TablePlaneResult* known) {
  DetectionScale s;
  s.table_distance_m = TableDistanceAlongAxis(depth_m, K, &s.how, known);
  s.frame_px_per_m = 0.5 * (K.fx + K.fy) / *s.table_distance_m;
  return s;
}

DetectionScale ScaleForFrame(const cv::Mat& depth_m, const Intrinsics& K, double model_px_per_m,
                             const refine::TablePlaneResult* known) {
  if (!(model_px_per_m > 0)) throw InputError("model_px_per_m must be positive");
  DetectionScale s = FrameScale(depth_m, K, known);
  s.model_px_per_m = model_px_per_m;
  const double raw = model_px_per_m / *s.frame_px_per_m;
  s.factor = std::clamp(raw, 0.2, 5.0);
  s.how += Fmt("; frame %.0f px/m, model %.0f px/m: resized by %.3f", *s.frame_px_per_m, model_px_per_m, s.factor);
  if (s.factor != raw) s.how += Fmt(" (clamped from %.3f)", raw);
  return s;
}

std::vector<GraspRect> DetectAtScale(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                                     double factor) {
  if (std::abs(factor - 1.0) < 1e-9) return detect(bgr, depth_m);
  const cv::Size size(std::max(1, static_cast<int>(std::lround(depth_m.cols * factor))),
                      std::max(1, static_cast<int>(std::lround(depth_m.rows * factor))));
  cv::Mat small_bgr, small_depth;
  if (!bgr.empty()) cv::resize(bgr, small_bgr, size, 0, 0, factor < 1 ? cv::INTER_AREA : cv::INTER_LINEAR);
  cv::resize(depth_m, small_depth, size, 0, 0, cv::INTER_NEAREST);
  // The exact factors per axis (the size was rounded).
  const double fx = static_cast<double>(size.width) / depth_m.cols,
               fy = static_cast<double>(size.height) / depth_m.rows;
  std::vector<GraspRect> rects = detect(small_bgr, small_depth);
  for (GraspRect& r : rects) {
    // A rectangle of the resized frame: its centre maps per axis; its sides (nearly isotropic factors) by the mean.
    const double f = 0.5 * (fx + fy);
    r.x = (r.x + 0.5) / fx - 0.5;
    r.y = (r.y + 0.5) / fy - 0.5;
    r.w /= f;
    r.h /= f;
  }
  return rects;
}

std::vector<GraspRect> DetectPyramid(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                                     const std::vector<double>& levels, int max_candidates, double prior_per_octave,
                                     double* level_of_best) {
  std::vector<GraspRect> all;
  double best_score = -std::numeric_limits<double>::infinity(), best_level = 1;
  for (double f : levels) {
    std::vector<GraspRect> r = DetectAtScale(detect, bgr, depth_m, f);
    for (GraspRect& g : r) g.score -= prior_per_octave * std::abs(std::log2(f));
    if (!r.empty() && r.front().score > best_score) best_score = r.front().score, best_level = f;
    all.insert(all.end(), r.begin(), r.end());
  }
  if (level_of_best) *level_of_best = best_level;
  NmsOptions nms;
  nms.max_keep = max_candidates;
  return all.empty() ? all : RotatedNms(std::move(all), nms);
}

refine::TabletopSegmentation SegmentFrame(const cv::Mat& depth_m, DepthKind kind, const Intrinsics& K,
                                          const refine::TabletopOptions& opt, const refine::TablePlaneResult* known) {
  const cv::Mat z = refine::ToZDepth(depth_m, kind, K);
  const refine::TablePlaneResult table = known ? *known : refine::FitTablePlane(z, K);
  return refine::SegmentTabletop(refine::HeightAboveTable(refine::FillHoles(z), K, table.plane), depth_m > 0, K,
                                 table.plane, opt);
}

namespace {

// Round-robin over the objects: every object's best, in the order of those scores, then every object's second
// best, and so on.
std::vector<GraspRect> RoundRobin(const std::vector<std::pair<int, GraspRect>>& labelled) {
  std::vector<std::vector<GraspRect>> per;  // per object, in the order of its first (best) detection
  std::map<int, size_t> slot;
  for (const auto& [label, g] : labelled) {
    const auto [it, added] = slot.emplace(label, per.size());
    if (added) per.emplace_back();
    per[it->second].push_back(g);
  }
  std::vector<GraspRect> out;
  for (size_t round = 0;; ++round) {
    bool any = false;
    for (const auto& list : per)
      if (round < list.size()) {
        out.push_back(list[round]);
        any = true;
      }
    if (!any) break;
  }
  return out;
}

}  // namespace

SpanRule SpanRuleFor(double max_opening_m, double px_per_m, double margin_px) {
  SpanRule r;
  r.margin_px = margin_px;
  if (max_opening_m > 0 && px_per_m > 0) r.max_width_px = max_opening_m * px_per_m;
  return r;
}

bool SpansObject(const GraspRect& g, const std::function<int(double, double)>& label_at, int label,
                 const SpanRule& rule) {
  if (rule.max_width_px > 0 && g.w > rule.max_width_px) return false;
  // Every pixel step from w/2 to w/2 + margin on both sides, where the fingers' tips sit, off the object.
  const double c = std::cos(g.theta), s = -std::sin(g.theta);
  const int steps = std::max(0, static_cast<int>(std::ceil(rule.margin_px)));
  for (int i = 0; i <= steps; ++i) {
    const double t = 0.5 * g.w + (steps ? rule.margin_px * i / steps : 0.0);
    if (label_at(g.x - t * c, g.y - t * s) == label || label_at(g.x + t * c, g.y + t * s) == label) return false;
  }
  return true;
}

bool SpansObject(const GraspRect& g, const refine::TabletopSegmentation& seg, int label, const SpanRule& rule) {
  return SpansObject(
      g, [&seg](double x, double y) { return seg.LabelAt(x, y); }, label, rule);
}

std::vector<GraspRect> OnObjects(const std::vector<GraspRect>& ranked, const refine::TabletopSegmentation& seg,
                                 const SpanRule& rule) {
  std::vector<std::pair<int, GraspRect>> fits, rest;
  for (const GraspRect& g : ranked) {
    const int label = seg.LabelAt(g.x, g.y);
    if (label <= 0) continue;
    (SpansObject(g, seg, label, rule) ? fits : rest).emplace_back(label, g);
  }
  std::vector<GraspRect> out = RoundRobin(fits);
  const std::vector<GraspRect> more = RoundRobin(rest);
  out.insert(out.end(), more.begin(), more.end());
  return out;
}

}  // namespace grasp::pipeline
