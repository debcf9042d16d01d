#include <grasp/bench/bench_refine.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/detect/metric.h>
#include <grasp/detect/overlay.h>
#include <grasp/refine/antipodal_baseline.h>
#include <grasp/refine/antipodal_check.h>
#include <grasp/refine/refiner.h>
#include <grasp/sim/grasp_truth.h>
#include <grasp/sim/synth.h>

namespace grasp::bench {

namespace {

// A perturbed image rectangle's grasp in the scene's table frame: its centre pixel's ray met at the object's top,
// the closing direction from the rectangle's axis there.
sim::TableGrasp LiftToScene(const sim::SynthScene& s, const GraspRect& r, double height, double opening_m) {
  const Eigen::Isometry3d& T = s.table_from_camera;
  const auto on_plane = [&](double u, double v) {
    const Eigen::Vector3d d = T.linear() * s.intrinsics.Ray(u, v);
    const Eigen::Vector3d o = T.translation();
    return Eigen::Vector3d(o + d * ((height - o.z()) / d.z()));
  };
  const Vec2 a = r.ClosingAxis();
  const Eigen::Vector3d c = on_plane(r.x, r.y), e = on_plane(r.x + 10 * a.x(), r.y + 10 * a.y());
  sim::TableGrasp g;
  g.center = c;
  g.axis = (e - c).normalized();
  g.opening_m = opening_m;
  return g;
}

// Height above the table as a colour map (0 to 80 mm, viridis; at or below the table dark), for overlays that
// show the geometry the refiner works on without the colour image.
cv::Mat HeightImage(const cv::Mat& height_m) {
  cv::Mat h8;
  height_m.convertTo(h8, CV_8U, 255.0 / 0.08);  // saturates below 0 and above 80 mm
  cv::Mat bgr;
  cv::applyColorMap(h8, bgr, cv::COLORMAP_VIRIDIS);
  bgr.setTo(cv::Scalar(20, 20, 20), height_m <= 0.002);
  return bgr;
}

// The part of `img` around the labelled rectangles, `margin` pixels wider on each side, at least 300 px wide,
// with a legend strip below it.
cv::Mat CropAround(const cv::Mat& img, const std::vector<LabelledGrasp>& labels, int margin) {
  double x0 = img.cols, y0 = img.rows, x1 = 0, y1 = 0;
  for (const auto& g : labels)
    for (const auto& p : ToCorners(g.rect)) {
      x0 = std::min(x0, p.x());
      y0 = std::min(y0, p.y());
      x1 = std::max(x1, p.x());
      y1 = std::max(y1, p.y());
    }
  if (labels.empty()) x0 = y0 = 0, x1 = img.cols, y1 = img.rows;
  const double grow = std::max(0.0, (300 - (x1 - x0 + 2 * margin)) / 2);
  const int l = std::clamp(static_cast<int>(x0 - margin - grow), 0, img.cols - 1);
  const int t = std::clamp(static_cast<int>(y0) - margin, 0, img.rows - 1);
  const int r = std::clamp(static_cast<int>(x1 + margin + grow), l + 1, img.cols);
  const int b = std::clamp(static_cast<int>(y1) + margin, t + 1, img.rows);
  cv::Mat out(b - t + 36, r - l, img.type(), cv::Scalar(0, 0, 0));
  img(cv::Rect(l, t, r - l, b - t)).copyTo(out(cv::Rect(0, 0, r - l, b - t)));
  cv::putText(out, "height above table, 0-80 mm", {4, b - t + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, {255, 255, 255}, 1,
              cv::LINE_AA);
  cv::putText(out, "approximate geometry (Cornell range image)", {4, b - t + 30}, cv::FONT_HERSHEY_SIMPLEX, 0.4,
              {255, 255, 255}, 1, cv::LINE_AA);
  return out;
}

}  // namespace

BenchRefineResult BenchRefine(const BenchRefineOptions& opt) {
  if (opt.scenes < 1)
    throw InputError("bench refine: scenes must be at least 1 (got " + std::to_string(opt.scenes) + ")");
  cv::setNumThreads(1);  // one core, as the target is stated
  BenchRefineResult res;
  res.options = opt;
  const sim::SynthOptions so;
  refine::RefineOptions ro;
  ro.gripper = so.gripper;
  ro.centre_along_face = opt.centre_along_face;
  ro.restarts = opt.restarts;
  ro.grasp_set = opt.grasp_set;
  refine::AntipodalBaselineOptions bo;
  std::mt19937_64 rng(opt.seed * 7919 + 1);
  std::normal_distribution<double> n(0, 1);
  MethodStats& ref = res.refiner;
  MethodStats& base = res.baseline;
  using clock = std::chrono::steady_clock;
  const auto ms_since = [](clock::time_point t) {
    return std::chrono::duration<double, std::milli>(clock::now() - t).count();
  };
  for (int i = 0; i < opt.scenes; ++i) {
    const sim::SynthScene s = sim::GenerateScene("pcd" + std::to_string(5000 + i), opt.seed * 1000003 + i, 100, so);
    const sim::RenderedScene r = sim::RenderScene(s, so);
    auto t0 = clock::now();
    const refine::PreparedScene ps = refine::PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, ro);
    ref.ms_image.push_back(ms_since(t0));
    t0 = clock::now();
    const auto bp = refine::PrepareAntipodalBaseline(ps.z_filled, s.intrinsics, bo);
    base.ms_image.push_back(ms_since(t0));
    refine::AntipodalBaselineOptions bo_px = bo;  // the check's thresholds in pixels, for the agreement
    bo_px.pixel_units = true;
    const auto bp_px = refine::PrepareAntipodalBaseline(ps.z_filled, s.intrinsics, bo_px);
    for (const auto& obj : s.objects)
      for (const auto& fam : obj.families) {
        // A ground-truth grasp of the family, then a detector's errors.
        const double t = std::uniform_real_distribution<double>(0, 1)(rng);
        Eigen::Vector3d c = fam.center_from_m + t * (fam.center_to_m - fam.center_from_m);
        Eigen::Vector3d axis = fam.closing_axis;
        if (fam.type == sim::GraspFamily::Type::kRevolute) {
          const double a = std::uniform_real_distribution<double>(0, kPi)(rng);
          axis = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
        }
        Eigen::Vector3d top_c = c;
        top_c.z() = fam.top_height_m;
        GraspRect in = sim::ProjectGrasp(s, top_c, axis, fam.opening_m, so.gripper.plate_size_m);
        in.x += 6 * n(rng);
        in.y += 6 * n(rng);
        in.theta = WrapAngle(in.theta + 12 * kPi / 180 * n(rng));
        in.w *= std::max(0.3, 1 + 0.2 * n(rng));
        const double zg = so.gripper.GraspHeight(fam.top_height_m);
        // Before: the perturbed grasp as it stands, closed from the full opening.
        const sim::TableGrasp before = LiftToScene(s, in, zg, in.w);
        const bool fc_before = sim::ExactForceClosure(s, before, so.gripper, ro.friction_mu).force_closure;
        const auto score = [&](MethodStats* m, const sim::TableGrasp& g, double ms) {
          const auto fe = sim::NearestFamily(s, g);
          const Eigen::Vector3d cam = s.table_from_camera.inverse() * g.center;
          m->center_px.push_back(fe->center_m * s.intrinsics.fx / cam.z());
          m->angle_deg.push_back(fe->angle_rad * 180 / kPi);
          m->width_mm.push_back(fe->width_m * 1000);
          m->width_signed_mm.push_back((g.opening_m - s.objects[fe->object].families[fe->family].width_m) * 1000);
          m->ms.push_back(ms);
          m->force_closure_before += fc_before;
          m->force_closure_after += sim::ExactForceClosure(s, g, so.gripper, ro.friction_mu).force_closure;
          ++m->candidates;
        };
        // The refiner.
        t0 = clock::now();
        const refine::RefinedGrasp rg = refine::Refine(ps, in, ro);
        const double ms_ref = ms_since(t0);
        sim::TableGrasp g;
        g.center = s.table_from_camera * rg.grasp3d.center_m;
        g.axis = s.table_from_camera.linear() * rg.grasp3d.closing_axis;
        g.opening_m = rg.grasp3d.opening_mm / 1000;
        score(&ref, g, ms_ref);
        {
          const bool metric = refine::CheckAntipodal(bp, rg.rect, ro.friction_mu).antipodal;
          const bool pixels = refine::CheckAntipodal(bp_px, rg.rect, ro.friction_mu).antipodal;
          CheckAgreement& a = res.dexnet_check;
          ++a.grasps;
          a.agree += metric == pixels;
          a.antipodal_metric += metric;
          a.antipodal_pixels += pixels;
        }
        if (opt.debug) {
          const auto ex = sim::ExactForceClosure(s, g, so.gripper, ro.friction_mu);
          const auto fe = sim::NearestFamily(s, g);
          std::cerr << s.id << " " << obj.kind << (fam.type == sim::GraspFamily::Type::kRevolute ? " rev" : " par")
                    << " w " << fam.width_m * 1000 << " fc " << ex.force_closure << " (" << ex.why << ") exact width "
                    << ex.width_m * 1000 << " a1 " << ex.angle1_rad / kDeg << " a2 " << ex.angle2_rad / kDeg
                    << " | ours open " << rg.grasp3d.opening_mm << " fc " << rg.quality.force_closure << " feas "
                    << rg.report.feasible << " " << rg.report.infeasible_reason << " c_err_mm " << fe->center_m * 1000
                    << " ang " << fe->angle_rad / kDeg << " z " << g.center.z() * 1000 << "\n";
        }
        // The baseline, on the same input.
        t0 = clock::now();
        bo.seed = rng();
        const auto br = refine::RunAntipodalBaseline(bp, in, so.gripper, bo);
        const double ms_base = ms_since(t0);
        sim::TableGrasp gb = LiftToScene(s, br.rect, zg, br.opening_mm / 1000);
        score(&base, gb, ms_base);
      }
  }
  return res;
}

OverlayBackground OverlayBackgroundFromString(const std::string& s) {
  if (s == "rgb") return OverlayBackground::kRgb;
  if (s == "height") return OverlayBackground::kHeight;
  throw InputError("overlay_background must be rgb or height (got " + s + ")");
}

BenchRefineDatasetResult BenchRefineDataset(const Dataset& ds, const std::string& dataset_name,
                                            const BenchRefineDatasetOptions& opt) {
  refine::RefineOptions ro;
  ro.gripper = opt.gripper;
  BenchRefineDatasetResult res;
  res.dataset = dataset_name;
  res.gripper = opt.gripper;
  res.intrinsics = refine::ChooseDatasetIntrinsics(ds, opt.intrinsics, opt.range_model);
  const Intrinsics& K = res.intrinsics.intrinsics;
  const bool approximate = res.intrinsics.approximate;
  MetricOptions mo;
  int drawn = 0;
  for (const Sample& s : ds.samples) {
    refine::PreparedScene scene;
    try {
      scene = refine::PrepareScene(LoadSampleDepth(s), ds.depth_kind, K, ro, approximate);
    } catch (const InputError& e) {
      res.warnings.push_back(s.id + ": " + e.what());
      res.skipped_unusable_depth += static_cast<int>(s.positives.size());
      continue;
    }
    std::vector<Corners> moved;
    for (const auto& g : s.positives) {
      const refine::RefinedGrasp before = refine::MeasureInput(scene, g.rect, ro);
      const refine::RefinedGrasp after = refine::Refine(scene, g.rect, ro);
      ++res.rectangles;
      res.force_closure_before += before.quality.force_closure && before.report.feasible;
      res.force_closure_after += after.quality.force_closure;
      res.metric_before += IsCorrectGrasp(g.rect, s.positives, mo);
      res.metric_after += IsCorrectGrasp(after.rect, s.positives, mo);
      if (after.report.refined) {
        ++res.refined;
        res.move_px.push_back(std::hypot(after.rect.x - g.rect.x, after.rect.y - g.rect.y));
        res.move_deg.push_back(AngleDiffModPi(after.rect.theta, g.rect.theta) * 180 / kPi);
        moved.push_back(ToCorners(after.rect));
      }
    }
    // Overlays of images where something was refined: labels in blue, the refined rectangles with their opening
    // edges in green and plates in red; on the height background drawn on a colour map of the height above the
    // table (derived from the depth alone), cropped around the labels.
    if (!opt.overlay_dir.empty() && drawn < opt.overlays && !moved.empty()) {
      const bool height = opt.overlay_background == OverlayBackground::kHeight;
      cv::Mat img = DrawOverlay(height ? HeightImage(scene.height_m) : ReadColor(s.rgb_path), s.positives, {}, false);
      for (const auto& c : moved) DrawRect(img, c, {0, 200, 0}, {0, 0, 255}, 2);
      if (height) img = CropAround(img, s.positives, 40);
      WriteImageAtomic(opt.overlay_dir / (s.id + "_refined.png"), img);
      ++drawn;
    }
  }
  return res;
}

}  // namespace grasp::bench
