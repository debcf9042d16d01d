#include <grasp/bench/bench_real.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <cmath>
#include <random>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/mat_file.h>
#include <grasp/core/math.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/polygon.h>
#include <grasp/pipeline/detect_frame.h>
#include <grasp/refine/antipodal_check.h>

namespace grasp::bench {
using namespace pipeline;
namespace fs = std::filesystem;
namespace {

double Ms(std::chrono::steady_clock::time_point a) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - a).count();
}

// The median absolute deviation about the median.
double Mad(const std::vector<double>& v) {
  const double m = Median(v);
  std::vector<double> d;
  for (double x : v) d.push_back(std::abs(x - m));
  return Median(d);
}

int LabelAt(const cv::Mat& labels, double x, double y) {
  const int u = static_cast<int>(std::lround(x)), v = static_cast<int>(std::lround(y));
  if (u < 0 || v < 0 || u >= labels.cols || v >= labels.rows) return -1;
  return labels.at<int>(v, u);
}

// Objects of GraspNet's meta.mat beside the frame: poses (3 x 4 x n, camera frame) and their class ids.
std::vector<RealObject> ObjectsFromMeta(const fs::path& meta, const Intrinsics& K) {
  const MatFile m = ReadMatFile(meta);
  const MatArray& poses = m.Get("poses");
  if (poses.dims.size() != 3 || poses.dims[0] != 3 || poses.dims[1] != 4)
    throw InputError(meta.string() + ": poses must be 3 x 4 x n");
  std::vector<RealObject> out;
  for (int k = 0; k < poses.dims[2]; ++k) {
    RealObject o;
    o.index = k;
    o.position_m = {poses.At(0, 3, k), poses.At(1, 3, k), poses.At(2, 3, k)};
    o.pixel = K.Project(o.position_m);
    out.push_back(o);
  }
  if (const auto it = m.arrays.find("cls_indexes"); it != m.arrays.end())
    for (size_t k = 0; k < out.size() && k < it->second.values.size(); ++k)
      out[k].class_id = static_cast<int>(it->second.values[k]);
  return out;
}

RealFrameResult RunFrame(const FramePaths& paths, const std::string& folder, const FrameDetector& detect,
                         const RealBenchOptions& opt) {
  RealFrameResult r;
  r.folder = folder;
  r.id = paths.id;
  const Frame f = LoadFrame(paths);
  const Intrinsics& K = f.camera.intrinsics;
  r.width = K.width;
  r.height = K.height;
  r.approximate = f.camera.source == IntrinsicsSource::kNominal || opt.nominal_folders.count(folder);
  auto t0 = std::chrono::steady_clock::now();
  const refine::PreparedScene scene =
      refine::PrepareScene(f.depth.depth_m, f.camera.depth_kind, K, opt.refine, r.approximate);
  r.prepare_ms = Ms(t0);
  r.prepare_stages = scene.timings;
  r.table_rms_mm = 1000 * scene.table.rms_m;
  r.table_inliers = scene.table.inlier_fraction;

  // The chain of `grasp detect --camera` (detect_frame.h) on the prepared scene's table.
  t0 = std::chrono::steady_clock::now();
  FrameDetectOptions fo;  // the defaults of `grasp detect --camera`, the gripper's opening for the spanning rule
  fo.model_px_per_m = opt.model_px_per_m;
  fo.objects_only = opt.objects_only;
  fo.depth_ranking = opt.depth_ranking;
  fo.tabletop = opt.tabletop;
  fo.max_opening_m = opt.refine.gripper.max_opening_m;
  fo.keep = std::max(fo.keep, opt.top_k);
  const FrameCamera camera{K, f.camera.depth_kind};
  const FrameDetection fd = DetectFrame(detect, f.bgr, f.depth.depth_m, &camera, fo, &scene);
  r.detect_ms = Ms(t0);
  r.scale = fd.scale;
  const std::vector<GraspRect>& detected = fd.detected;
  const std::vector<GraspRect>& on_objects = fd.on_objects;
  const refine::TabletopSegmentation& seg = *fd.objects;
  r.detections = static_cast<int>(detected.size());
  r.tabletop_objects = static_cast<int>(seg.objects.size());
  r.detections_on_objects = static_cast<int>(on_objects.size());
  r.tabletop = seg.Summary();
  std::vector<GraspRect> ranked = fd.ranked;
  if (opt.objects_only && on_objects.empty()) r.tabletop += "; no detection on them: the detector's ranking kept";
  if (static_cast<int>(ranked.size()) > opt.top_k) ranked.resize(opt.top_k);

  t0 = std::chrono::steady_clock::now();
  for (const GraspRect& in : ranked) {
    RealGrasp g;
    g.detected = in;
    g.refined = refine::Refine(scene, in, opt.refine);
    g.moved_px = std::hypot(g.refined.rect.x - in.x, g.refined.rect.y - in.y);
    g.turned_deg = AngleDiffModPi(g.refined.rect.theta, in.theta) / kDeg;
    r.force_closure += g.refined.quality.force_closure;
    r.grasps.push_back(std::move(g));
  }
  r.refine_ms = Ms(t0) + r.prepare_ms;
  r.grasp_set_ms = scene.grasp_set->BuildMs();

  cv::Mat labels;  // the mask's objects, where the frame has a mask
  if (!f.mask.empty()) cv::connectedComponents(f.mask > 0, labels, 8, CV_32S);
  if (!f.mask.empty() && !ranked.empty()) {
    // The ranking's spanning rule (3 px beyond w/2, no wider than the gripper opens) against the mask's objects.
    const auto label_at = [&labels](double x, double y) { return LabelAt(labels, x, y); };
    const auto check = [&](const GraspRect& top, std::optional<bool>* on, std::optional<bool>* leaves) {
      const int obj = LabelAt(labels, top.x, top.y);
      *on = obj > 0;
      if (obj > 0) *leaves = SpansObject(top, label_at, obj, fd.span);
    };
    check(ranked.front(), &r.top1_on_object, &r.top1_line_leaves_object);
    check(detected.front(), &r.detector_top1_on_object, &r.detector_top1_line_leaves_object);
    check(r.grasps.front().refined.rect, &r.refined_top1_on_object, &r.refined_top1_line_leaves_object);
    // What `grasp plan` executes: the first refined grasp in force closure, in the kept ranking (none: a failure).
    r.executed_top1_on_object = false;
    r.executed_top1_line_leaves_object = false;
    for (const RealGrasp& g : r.grasps)
      if (g.refined.quality.force_closure) {
        check(g.refined.rect, &r.executed_top1_on_object, &r.executed_top1_line_leaves_object);
        break;
      }
  }

  // Stability: every refined grasp perturbed stability_trials times and refined again, each trial counted where it
  // lands (trials_*: over every grasp; stability_*, as before: over the grasps the refiner replaced, a trial it does
  // not replace coming back as perturbed).
  std::vector<double> frame_c, frame_a, all_c, all_a;
  for (RealGrasp& g : r.grasps) {
    if (opt.stability_trials <= 0) continue;
    std::mt19937_64 rng(opt.seed);
    std::normal_distribution<double> n(0, 1);
    std::vector<double> xs, ys, th;
    for (int k = 0; k < opt.stability_trials; ++k) {
      GraspRect p = g.refined.rect;
      p.x += opt.sigma_center_px * n(rng);
      p.y += opt.sigma_center_px * n(rng);
      p.theta = WrapAngle(p.theta + opt.sigma_angle_deg * kDeg * n(rng));
      const refine::RefinedGrasp q = refine::Refine(scene, p, opt.refine);
      xs.push_back(q.rect.x);
      ys.push_back(q.rect.y);
      th.push_back(AngleDiffModPi(q.rect.theta, g.refined.rect.theta) / kDeg);  // signed, about the grasp
      if (g.refined.report.refined) {
        g.stability_refined += q.report.refined;
        g.stability_trials.push_back(
            {p, q.rect, q.report.refined, q.report.centred_along_face, q.quality.force_closure});
      }
    }
    std::vector<double> radial;
    const double mx = Median(xs), my = Median(ys);
    for (size_t k = 0; k < xs.size(); ++k) radial.push_back(std::hypot(xs[k] - mx, ys[k] - my));
    g.trials_center_mad_px = Median(radial);
    g.trials_angle_mad_deg = Mad(th);
    all_c.push_back(*g.trials_center_mad_px);
    all_a.push_back(*g.trials_angle_mad_deg);
    if (!g.refined.report.refined) continue;
    g.stability_center_mad_px = g.trials_center_mad_px;
    g.stability_angle_mad_deg = g.trials_angle_mad_deg;
    frame_c.push_back(*g.stability_center_mad_px);
    frame_a.push_back(*g.stability_angle_mad_deg);
  }
  if (!frame_c.empty()) {
    r.stability_center_mad_px = Median(frame_c);
    r.stability_angle_mad_deg = Median(frame_a);
  }
  if (!all_c.empty()) {
    r.stability_all_center_mad_px = Median(all_c);
    r.stability_all_angle_mad_deg = Median(all_a);
  }

  // Force closure where it matters: grasps on objects (the mask's, else the segmentation's), duplicates left out.
  {
    std::vector<GraspRect> kept;
    for (RealGrasp& g : r.grasps) {
      const GraspRect& q = g.refined.rect;
      g.on_object = labels.empty() ? seg.LabelAt(q.x, q.y) > 0 : LabelAt(labels, q.x, q.y) > 0;
      g.duplicate = std::any_of(kept.begin(), kept.end(), [&](const GraspRect& k) { return RectIoU(k, q) > 0.5; });
      if (g.duplicate) continue;
      kept.push_back(q);
      if (!g.on_object) continue;
      ++r.unique_on_object;
      r.unique_on_object_force_closure += g.refined.quality.force_closure;
    }
  }

  const fs::path meta = paths.depth.parent_path() / "meta.mat";
  if (fs::is_regular_file(meta)) {
    r.objects = ObjectsFromMeta(meta, K);
    // Every detection kept (on the table's objects, when objects_only), not only the top-k: each object should be
    // reachable by some detection.
    const std::vector<GraspRect>& all = opt.objects_only && !on_objects.empty() ? on_objects : detected;
    refine::AntipodalBaselineOptions ab;
    ab.friction_mu = opt.refine.friction_mu;
    const refine::AntipodalBaselinePrepared prepared = refine::PrepareAntipodalBaseline(scene.z_filled, K, ab);
    std::vector<std::pair<GraspRect, bool>> tried;  // (input, from a proposal)
    for (const GraspRect& in : all) tried.push_back({in, false});
    if (opt.object_proposals) {
      const GripperModel& gr = opt.refine.gripper;
      const double margin_px = seg.px_per_m * gr.clearance_m;
      const double max_px = seg.px_per_m * (gr.max_opening_m - 2 * gr.clearance_m);
      for (const refine::TabletopObject& obj : seg.objects)
        for (const GraspRect& p : refine::FootprintProposals(seg, obj, margin_px, max_px)) tried.push_back({p, true});
    }
    for (const auto& [in, proposal] : tried) {
      const refine::RefinedGrasp g = refine::Refine(scene, in, opt.refine);
      // The object whose origin is nearest the grasp's 3-D centre, within object_radius_m.
      int best = -1;
      double bd = opt.object_radius_m;
      for (const RealObject& o : r.objects) {
        const double d = (g.grasp3d.center_m - o.position_m).norm();
        if (d < bd) {
          bd = d;
          best = o.index;
        }
      }
      if (best < 0) continue;
      RealObject& o = r.objects[best];
      (proposal ? o.proposals_near : o.grasps_near) += 1;
      if (!g.quality.force_closure) continue;
      const bool antipodal = refine::CheckAntipodal(prepared, g.rect, opt.refine.friction_mu).antipodal;
      o.force_closure_with_proposals = true;
      o.antipodal_baseline_with_proposals = o.antipodal_baseline_with_proposals || antipodal;
      if (proposal) continue;
      o.force_closure = true;
      o.antipodal_baseline = o.antipodal_baseline || antipodal;
    }
  }
  if (opt.draw && !f.bgr.empty()) {
    r.overlay = f.bgr.clone();
    if (!f.mask.empty()) {
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(f.mask > 0, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      cv::drawContours(r.overlay, contours, -1, {255, 128, 0}, 1);
    }
    {
      std::vector<std::vector<cv::Point>> contours;
      cv::findContours(seg.labels > 0, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
      cv::drawContours(r.overlay, contours, -1, {0, 220, 255}, 1);  // objects found on the table (yellow)
    }
    for (const RealObject& o : r.objects)
      cv::circle(r.overlay, cv::Point(cvRound(o.pixel.x()), cvRound(o.pixel.y())), 6, {255, 128, 0}, 2);
    for (const RealGrasp& g : r.grasps) DrawRect(r.overlay, ToCorners(g.detected), {0, 0, 0}, {0, 0, 0}, 1);
    for (const RealGrasp& g : r.grasps) {
      const cv::Scalar c = g.refined.quality.force_closure ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 255);
      DrawRect(r.overlay, ToCorners(g.refined.rect), c, c, 2);
    }
  }
  return r;
}

}  // namespace

RealBenchResult RunRealBench(const fs::path& root, const FrameDetector& detect, const RealBenchOptions& options) {
  RealBenchResult out;
  for (const FramePaths& p : FindFrames(root)) {
    const std::string folder = fs::path(p.id).begin()->string();
    try {
      out.frames.push_back(RunFrame(p, folder, detect, options));
    } catch (const InputError& e) {
      RealFrameResult r;
      r.folder = folder;
      r.id = p.id;
      r.error = e.what();
      out.frames.push_back(r);
    }
  }
  return out;
}

}  // namespace grasp::bench
