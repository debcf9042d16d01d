#include <grasp/bench/bench_real.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <cmath>
#include <random>

#include <nlohmann/json.hpp>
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
  FrameDetectOptions fo;
  fo.model_px_per_m = opt.model_px_per_m;
  fo.objects_only = opt.objects_only;
  fo.tabletop = opt.tabletop;
  const FrameDetection fd = DetectFrame(detect, f.bgr, f.depth.depth_m, f.camera.depth_kind, K, fo, &scene);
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

  if (!f.mask.empty() && !ranked.empty()) {
    cv::Mat labels;
    cv::connectedComponents(f.mask > 0, labels, 8, CV_32S);
    const auto check = [&](const GraspRect& top, std::optional<bool>* on, std::optional<bool>* leaves) {
      const int obj = LabelAt(labels, top.x, top.y);
      *on = obj > 0;
      if (obj > 0) {
        const Eigen::Vector2d dir(std::cos(top.theta), -std::sin(top.theta));
        const Eigen::Vector2d a = Eigen::Vector2d(top.x, top.y) - 0.5 * top.w * dir;
        const Eigen::Vector2d b = Eigen::Vector2d(top.x, top.y) + 0.5 * top.w * dir;
        *leaves = LabelAt(labels, a.x(), a.y()) != obj && LabelAt(labels, b.x(), b.y()) != obj;
      }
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
    cv::Mat mask_labels;
    if (!f.mask.empty()) cv::connectedComponents(f.mask > 0, mask_labels, 8, CV_32S);
    std::vector<GraspRect> kept;
    for (RealGrasp& g : r.grasps) {
      const GraspRect& q = g.refined.rect;
      g.on_object = mask_labels.empty() ? seg.LabelAt(q.x, q.y) > 0 : LabelAt(mask_labels, q.x, q.y) > 0;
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

nlohmann::json ToJson(const RealBenchResult& r, const RealBenchOptions& opt) {
  nlohmann::json frames = nlohmann::json::array();
  std::vector<double> det_ms, ref_ms, prep_ms, map_ms, mad_c, mad_a, table_rms, frame_ms, all_c, all_a, moved, turned;
  int unique_on_object = 0, unique_on_object_fc = 0;
  int grasps = 0, fc = 0, masked = 0, on_object = 0, leaves = 0, objects = 0, objects_fc = 0, objects_both = 0;
  int objects_fc_prop = 0, objects_both_prop = 0;
  int det_on_object = 0, det_leaves = 0, ref_on_object = 0, ref_leaves = 0, exe_on_object = 0, exe_leaves = 0;
  const auto opt_json = [](const auto& v) { return v ? nlohmann::json(*v) : nlohmann::json(); };
  for (const RealFrameResult& f : r.frames) {
    if (!f.error.empty()) {
      frames.push_back({{"id", f.id}, {"error", f.error}});
      continue;
    }
    const auto rect = [](const GraspRect& r) {
      return nlohmann::json{{"x", r.x}, {"y", r.y}, {"theta", r.theta}, {"w", r.w}, {"h", r.h}};
    };
    const auto trials = [&](const RealGrasp& x) {
      nlohmann::json t = nlohmann::json::array();
      for (const RealGrasp::Trial& k : x.stability_trials)
        t.push_back({{"perturbed", rect(k.perturbed)},
                     {"result", rect(k.result)},
                     {"replaced", k.replaced},
                     {"centred_along_face", k.centred},
                     {"force_closure", k.force_closure}});
      return t;
    };
    nlohmann::json g = nlohmann::json::array();
    for (const RealGrasp& x : f.grasps)
      g.push_back({{"detected",
                    {{"x", x.detected.x},
                     {"y", x.detected.y},
                     {"theta", x.detected.theta},
                     {"w", x.detected.w},
                     {"h", x.detected.h},
                     {"score", x.detected.score}}},
                   {"refined", rect(x.refined.rect)},
                   {"force_closure", x.refined.quality.force_closure},
                   {"feasible", x.refined.report.feasible},
                   {"opening_mm", x.refined.grasp3d.opening_mm},
                   {"moved_px", x.moved_px},
                   {"turned_deg", x.turned_deg},
                   {"refined_replaced_input", x.refined.report.refined},
                   {"centred_along_face", x.refined.report.centred_along_face},
                   {"stability_center_mad_px", opt_json(x.stability_center_mad_px)},
                   {"stability_angle_mad_deg", opt_json(x.stability_angle_mad_deg)},
                   {"stability_trials_refined", x.stability_refined},
                   {"trials_center_mad_px", opt_json(x.trials_center_mad_px)},
                   {"trials_angle_mad_deg", opt_json(x.trials_angle_mad_deg)},
                   {"on_object", x.on_object},
                   {"duplicate", x.duplicate},
                   {"stability_trials", trials(x)}});
    nlohmann::json objs = nlohmann::json::array();
    for (const RealObject& o : f.objects) {
      objs.push_back({{"index", o.index},
                      {"class_id", o.class_id},
                      {"pixel", {o.pixel.x(), o.pixel.y()}},
                      {"grasps_near", o.grasps_near},
                      {"force_closure", o.force_closure},
                      {"antipodal_baseline", o.antipodal_baseline},
                      {"proposals_near", o.proposals_near},
                      {"force_closure_with_proposals", o.force_closure_with_proposals},
                      {"antipodal_baseline_with_proposals", o.antipodal_baseline_with_proposals}});
      ++objects;
      objects_fc += o.force_closure;
      objects_both += o.force_closure && o.antipodal_baseline;
      objects_fc_prop += o.force_closure_with_proposals;
      objects_both_prop += o.force_closure_with_proposals && o.antipodal_baseline_with_proposals;
    }
    frames.push_back({{"id", f.id},
                      {"size", {f.width, f.height}},
                      {"approximate", f.approximate},
                      {"table_rms_mm", f.table_rms_mm},
                      {"table_inliers", f.table_inliers},
                      {"scale", {{"factor", f.scale.factor}, {"how", f.scale.how}}},
                      {"grasps", g},
                      {"force_closure", f.force_closure},
                      {"top1_on_object", opt_json(f.top1_on_object)},
                      {"top1_line_leaves_object", opt_json(f.top1_line_leaves_object)},
                      {"refined_top1_on_object", opt_json(f.refined_top1_on_object)},
                      {"refined_top1_line_leaves_object", opt_json(f.refined_top1_line_leaves_object)},
                      {"executed_top1_on_object", opt_json(f.executed_top1_on_object)},
                      {"executed_top1_line_leaves_object", opt_json(f.executed_top1_line_leaves_object)},
                      {"detector_top1_on_object", opt_json(f.detector_top1_on_object)},
                      {"detector_top1_line_leaves_object", opt_json(f.detector_top1_line_leaves_object)},
                      {"tabletop", {{"objects", f.tabletop_objects}, {"summary", f.tabletop}}},
                      {"detections", f.detections},
                      {"detections_on_objects", f.detections_on_objects},
                      {"stability_center_mad_px", opt_json(f.stability_center_mad_px)},
                      {"stability_angle_mad_deg", opt_json(f.stability_angle_mad_deg)},
                      {"stability_all_center_mad_px", opt_json(f.stability_all_center_mad_px)},
                      {"stability_all_angle_mad_deg", opt_json(f.stability_all_angle_mad_deg)},
                      {"unique_on_object", f.unique_on_object},
                      {"unique_on_object_force_closure", f.unique_on_object_force_closure},
                      {"objects", objs},
                      {"ms_prepare", f.prepare_ms},
                      {"ms_prepare_stages",
                       {{"z_depth", f.prepare_stages.z_depth_ms},
                        {"fill", f.prepare_stages.fill_ms},
                        {"table", f.prepare_stages.table_ms},
                        {"height_map", f.prepare_stages.height_map_ms},
                        {"heights", f.prepare_stages.heights_ms}}},
                      {"ms_detect", f.detect_ms},
                      {"ms_refine", f.refine_ms},
                      {"ms_frame", f.detect_ms + f.refine_ms}});
    det_ms.push_back(f.detect_ms);
    ref_ms.push_back(f.refine_ms);
    prep_ms.push_back(f.prepare_ms);
    map_ms.push_back(f.prepare_stages.height_map_ms);
    table_rms.push_back(f.table_rms_mm);
    frame_ms.push_back(f.detect_ms + f.refine_ms);
    unique_on_object += f.unique_on_object;
    unique_on_object_fc += f.unique_on_object_force_closure;
    for (const RealGrasp& x : f.grasps) {
      if (x.stability_center_mad_px) {
        mad_c.push_back(*x.stability_center_mad_px);
        mad_a.push_back(*x.stability_angle_mad_deg);
      }
      if (x.trials_center_mad_px) {
        all_c.push_back(*x.trials_center_mad_px);
        all_a.push_back(*x.trials_angle_mad_deg);
      }
      moved.push_back(x.moved_px);
      turned.push_back(std::abs(x.turned_deg));
    }
    grasps += static_cast<int>(f.grasps.size());
    fc += f.force_closure;
    if (f.top1_on_object) {
      ++masked;
      on_object += *f.top1_on_object;
      leaves += *f.top1_on_object && f.top1_line_leaves_object.value_or(false);
      ref_on_object += f.refined_top1_on_object.value_or(false);
      ref_leaves += f.refined_top1_on_object.value_or(false) && f.refined_top1_line_leaves_object.value_or(false);
      exe_on_object += f.executed_top1_on_object.value_or(false);
      exe_leaves += f.executed_top1_on_object.value_or(false) && f.executed_top1_line_leaves_object.value_or(false);
      det_on_object += f.detector_top1_on_object.value_or(false);
      det_leaves += f.detector_top1_on_object.value_or(false) && f.detector_top1_line_leaves_object.value_or(false);
    }
  }
  const auto nan_null = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); };
  return {{"format", "grasp-bench-real/1"},
          {"top_k", opt.top_k},
          {"objects_only", opt.objects_only},
          {"gripper_max_opening_mm", 1000 * opt.refine.gripper.max_opening_m},
          {"model_px_per_m", opt.model_px_per_m},
          {"model_scale", opt.model_scale},
          {"frames", frames},
          {"total",
           {{"frames", frames.size()},
            {"table_rms_mm_median", nan_null(Median(table_rms))},
            {"grasps_refined", grasps},
            {"force_closure", fc},
            {"masked_frames", masked},
            {"top1_on_object", on_object},
            {"top1_on_object_line_leaves_both_sides", leaves},
            {"refined_top1_on_object", ref_on_object},
            {"refined_top1_on_object_line_leaves_both_sides", ref_leaves},
            {"executed_top1_on_object", exe_on_object},
            {"executed_top1_on_object_line_leaves_both_sides", exe_leaves},
            {"detector_top1_on_object", det_on_object},
            {"detector_top1_on_object_line_leaves_both_sides", det_leaves},
            {"objects_with_pose", objects},
            {"objects_force_closure", objects_fc},
            {"objects_force_closure_and_antipodal_baseline", objects_both},
            {"objects_force_closure_with_proposals", objects_fc_prop},
            {"objects_force_closure_and_antipodal_baseline_with_proposals", objects_both_prop},
            {"stability_grasps", mad_c.size()},
            {"stability_center_mad_px_median", nan_null(Median(mad_c))},
            {"stability_angle_mad_deg_median", nan_null(Median(mad_a))},
            {"stability_all_grasps", all_c.size()},
            {"stability_all_center_mad_px_median", nan_null(Median(all_c))},
            {"stability_all_angle_mad_deg_median", nan_null(Median(all_a))},
            {"unique_on_object_grasps", unique_on_object},
            {"unique_on_object_force_closure", unique_on_object_fc},
            {"moved_px_median", nan_null(Median(moved))},
            {"turned_deg_median", nan_null(Median(turned))},
            {"ms_frame_median", nan_null(Median(frame_ms))},
            {"ms_detect_median", nan_null(Median(det_ms))},
            {"ms_refine_median", nan_null(Median(ref_ms))},
            {"ms_prepare_median", nan_null(Median(prep_ms))},
            {"ms_height_map_median", nan_null(Median(map_ms))}}}};
}

}  // namespace grasp::bench
