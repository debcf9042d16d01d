// grasp refine | bench refine
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <random>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/imgproc.hpp>

#include "apps/app_util.h"
#include <grasp/core/image_io.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions.h>
#include <grasp/sim/synth.h>
#include <grasp/refine/antipodal_baseline.h>
#include <grasp/sim/grasp_truth.h>
#include <grasp/refine/refiner.h>

namespace grasp::app {

namespace {

using refine::PreparedScene;
using refine::RefinedGrasp;
using refine::RefineOptions;

nlohmann::json Vec3(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

nlohmann::json Grasp3dJson(const RefinedGrasp& g, bool approximate) {
  const auto& q = g.quality;
  const auto& r = g.report;
  nlohmann::json j = {
      {"center_m", Vec3(g.grasp3d.center_m)},
      {"contacts_m", {Vec3(g.grasp3d.contact1_m), Vec3(g.grasp3d.contact2_m)}},
      {"closing_axis", Vec3(g.grasp3d.closing_axis)},
      {"approach", Vec3(g.grasp3d.approach)},
      {"opening_mm", g.grasp3d.opening_mm},
      {"approach_depth_mm", g.grasp3d.approach_depth_mm},
      {"grasp_height_mm", g.grasp3d.grasp_height_mm},
      {"quality",
       {{"antipodal_angle_deg", q.antipodal_angle_deg},
        {"edge_distance_mm", q.edge_distance_mm},
        {"clearance_mm", q.clearance_mm}}},
      {"force_closure", q.force_closure},
      {"feasible", r.feasible},
      {"approximate", approximate}};
  if (!r.feasible) j["infeasible_reason"] = r.infeasible_reason;
  return j;
}

nlohmann::json ReportJson(const RefinedGrasp& g) {
  const auto& r = g.report;
  nlohmann::json shares = nlohmann::json::object();
  for (const auto& s : r.shares) shares[s.name] = s.cost;
  return {{"refined", r.refined},           {"converged", r.converged},     {"cost_initial", r.cost_initial}, {"cost_global", r.cost_global},
          {"cost_final", r.cost_final},   {"iterations", r.iterations},     {"global_evaluations", r.global_evaluations},
          {"dominant", r.dominant},       {"costs", shares},                {"ms", r.seconds * 1000}};
}

// Refines every grasp of one image's list in place; returns the refined rectangles (for overlays) and adds the
// number in force closure to *closures.
std::vector<GraspRect> RefineImage(const PreparedScene& scene, ImagePredictions* im, const RefineOptions& opt,
                                   size_t* closures) {
  std::vector<GraspRect> rects;
  for (auto& g : im->grasps) {
    const GraspRect in = g.rect;
    const RefinedGrasp r = refine::Refine(scene, in, opt);
    g.extra["input"] = {{"x", in.x}, {"y", in.y}, {"theta", in.theta}, {"w", in.w}, {"h", in.h}};
    g.extra["grasp3d"] = Grasp3dJson(r, scene.approximate);
    g.extra["refine_report"] = ReportJson(r);
    g.rect = r.rect;
    g.rect.score = in.score;
    rects.push_back(g.rect);
    *closures += r.quality.force_closure;
  }
  return rects;
}

}  // namespace

// The intrinsics for a dataset's depth: the given file, else the dataset's intrinsics.json, else, for range depth
// (Cornell, whose intrinsics were never published), with range_model "table" the effective intrinsics that make
// the table planar, estimated from up to eight of its images (refine/depth_geometry.h), or with "nominal" the
// nominal Kinect intrinsics. Both are announced on stderr; *approximate is set unless the intrinsics came with the
// data as z-depth. *info (when given) receives where they came from and, when estimated, how flat the table became.
static Intrinsics DatasetIntrinsics(const Dataset& ds, const std::string& path, const std::string& range_model,
                                    bool* approximate, nlohmann::json* info = nullptr) {
  Intrinsics K;
  *approximate = ds.depth_kind != DepthKind::kZ;
  nlohmann::json j;
  if (range_model != "table" && range_model != "nominal")
    throw InputError("--range-model must be table or nominal (got " + range_model + ")");
  if (!path.empty()) {
    K = LoadIntrinsics(path);
    j["source"] = path;
  } else if (std::filesystem::exists(ds.root / "intrinsics.json")) {
    K = LoadIntrinsics(ds.root / "intrinsics.json");
    j["source"] = (ds.root / "intrinsics.json").string();
  } else if (ds.depth_kind == DepthKind::kRange && range_model == "table" && !ds.samples.empty()) {
    *approximate = true;
    std::vector<cv::Mat> images;
    const size_t n = std::min<size_t>(8, ds.samples.size());
    for (size_t i = 0; i < n; ++i) images.push_back(LoadSampleDepth(ds.samples[i * ds.samples.size() / n]));
    const refine::DatasetRangeIntrinsics est = refine::EstimateDatasetRangeIntrinsics(images, Intrinsics::NominalKinect());
    K = est.K;
    std::vector<double> before, after, within_before, within_after;
    for (const auto& f : est.fits) {
      before.push_back(f.median_residual_before_m * 1000);
      after.push_back(f.median_residual_after_m * 1000);
      within_before.push_back(f.within_before);
      within_after.push_back(f.within_after);
    }
    const auto median = [](std::vector<double> v) {
      std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
      return v[v.size() / 2];
    };
    j["source"] = "estimated: the effective intrinsics under which the table is planar (approximate geometry)";
    j["images_fitted"] = est.fits.size();
    j["images_used"] = est.used;
    j["table_residual_mm_median_nominal"] = median(before);
    j["table_residual_mm_median_estimated"] = median(after);
    j["table_within_5mm_nominal"] = median(within_before);
    j["table_within_5mm_estimated"] = median(within_after);
    std::cerr << "note: no intrinsics given or found; estimated the range image's effective intrinsics from the "
                 "table's planarity over "
              << est.used << " of " << est.fits.size() << " images: f = " << K.fx << ", cx = " << K.cx
              << ", cy = " << K.cy << " (table residual median " << median(before) << " mm with nominal Kinect "
              << "intrinsics, " << median(after) << " mm with these): geometry and metric results are approximate\n";
  } else {
    K = Intrinsics::NominalKinect();
    *approximate = true;
    j["source"] = "nominal Kinect (approximate geometry)";
    std::cerr << "note: no intrinsics given or found; using nominal Kinect intrinsics (fx = " << K.fx
              << "): metric results are approximate\n";
  }
  j["fx"] = K.fx;
  j["fy"] = K.fy;
  j["cx"] = K.cx;
  j["cy"] = K.cy;
  if (info) *info = j;
  return K;
}

std::pair<size_t, size_t> RefineDataset(const Dataset& ds, const std::string& intrinsics_path,
                                        const refine::RefineOptions& opt, Predictions* p,
                                        const std::string& overlay_dir) {
  size_t total = 0, closures = 0;
  bool approximate = false;
  const Intrinsics K = DatasetIntrinsics(ds, intrinsics_path, "table", &approximate);
  for (auto& im : p->images) {
    const Sample* s = ds.Find(im.id);
    if (!s) throw InputError("predictions: image " + im.id + " is not in " + ds.root.string());
    PreparedScene scene;
    try {
      scene = refine::PrepareScene(LoadSampleDepth(*s), ds.depth_kind, K, opt, approximate);
    } catch (const InputError& e) {  // this image's grasps are reported, the others go on
      std::cerr << "warning: " << im.id << ": " << e.what() << "; its grasps are not refined\n";
      for (auto& g : im.grasps)
        g.extra["grasp3d"] = {{"feasible", false}, {"force_closure", false},
                              {"infeasible_reason", std::string("depth unusable: ") + e.what()}};
      total += im.grasps.size();
      continue;
    }
    const auto rects = RefineImage(scene, &im, opt, &closures);
    total += rects.size();
    if (!overlay_dir.empty())
      WriteImageAtomic(std::filesystem::path(overlay_dir) / (im.id + "_refined.png"),
                       DrawOverlay(ReadColor(s->rgb_path), s->positives, rects));
  }
  return {total, closures};
}

void AddRefine(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string rgb, depth, intrinsics, in, out, overlay, overlay_dir, dir, gripper, depth_kind = "z";
    double mu = 0.5;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "refine", "Refine grasp rectangles against the depth (Ceres + NLopt) and lift them to 3-D grasps in millimetres");
  sub->add_option("--rgb", o->rgb, "Colour image (for the overlay; with --depth)");
  sub->add_option("--depth", o->depth, "Depth image: .tiff float metres or .png 16-bit millimetres");
  sub->add_option("--depth-kind", o->depth_kind, "z (along the optical axis) or range (Euclidean)")
      ->check(CLI::IsMember({"z", "range"}));
  sub->add_option("--intrinsics", o->intrinsics, "Camera intrinsics JSON {fx, fy, cx, cy, width, height}");
  sub->add_option("--dataset", o->dir, "Refine every image of a dataset instead (depth kind and intrinsics from it)");
  sub->add_option("--in", o->in, "Predictions to refine")->required();
  sub->add_option("--out", o->out, "Refined predictions (the input's format plus grasp3d)")->required();
  sub->add_option("--overlay", o->overlay, "Overlay PNG (single image)");
  sub->add_option("--overlay-dir", o->overlay_dir, "Folder of overlays (dataset)");
  sub->add_option("--gripper", o->gripper, "Gripper geometry JSON (default: the Dobot Magician gripper kit)");
  sub->add_option("--mu", o->mu, "Friction coefficient of the friction-cone test");
  cmds.push_back({sub, [o]() {
                    RefineOptions opt;
                    opt.friction_mu = o->mu;
                    if (!o->gripper.empty()) opt.gripper = LoadGripper(o->gripper);
                    Predictions p = LoadPredictions(o->in);
                    size_t total = 0, closures = 0;
                    if (!o->dir.empty()) {
                      Dataset ds = LoadDatasetVerbose(o->dir);
                      const auto counts = RefineDataset(ds, o->intrinsics, opt, &p, o->overlay_dir);
                      total += counts.first;
                      closures += counts.second;
                    } else {
                      if (o->depth.empty() || o->intrinsics.empty())
                        throw InputError("--depth and --intrinsics are required (or give --dataset)");
                      if (p.images.size() != 1)
                        throw InputError(o->in + ": with --depth the predictions must hold exactly one image (found " +
                                         std::to_string(p.images.size()) + ")");
                      const Intrinsics K = LoadIntrinsics(o->intrinsics);
                      const cv::Mat depth = ReadDepth(o->depth);
                      const DepthKind kind = DepthKindFromString(o->depth_kind);
                      const PreparedScene scene = refine::PrepareScene(depth, kind, K, opt, kind == DepthKind::kRange);
                      const auto rects = RefineImage(scene, &p.images[0], opt, &closures);
                      total += rects.size();
                      if (!o->overlay.empty()) {
                        if (o->rgb.empty()) throw InputError("--overlay needs --rgb");
                        WriteImageAtomic(o->overlay, DrawOverlay(ReadColor(o->rgb), {}, rects));
                      }
                    }
                    SavePredictions(o->out, p);
                    std::cout << "refined " << total << " grasps (" << closures << " in force closure) -> " << o->out
                              << "\n";
                    return 0;
                  }});
}

// ---------------------------------------------------------------------------------------------------------------
// grasp bench refine

namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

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

struct MethodStats {
  std::vector<double> center_px, angle_deg, width_mm, width_signed_mm, ms;
  int fc_before = 0, fc_after = 0, n = 0;
  nlohmann::json Json(const std::vector<double>& ms_image) const {
    return {{"center_err_px_median", Median(center_px)},
            {"angle_err_deg_median", Median(angle_deg)},
            {"width_err_mm_median", Median(width_mm)},
            {"width_bias_mm_median", Median(width_signed_mm)},
            {"force_closure_before", n ? static_cast<double>(fc_before) / n : 0.0},
            {"force_closure_after", n ? static_cast<double>(fc_after) / n : 0.0},
            {"ms_per_candidate_median", Median(ms)},
            {"ms_per_image_median", Median(ms_image)},
            {"candidates", n}};
  }
};

}  // namespace

namespace {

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

void AddBenchRefineDataset(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, gripper, intrinsics, out, overlay_dir, range_model = "table", overlay_background = "rgb";
    int overlays = 4;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = bench.add_subcommand(
      "refine-dataset", "Refine a dataset's labelled positive rectangles: antipodal test before and after, movement, "
                        "and how many still pass the rectangle metric against the labels");
  sub->add_option("--dataset", o->dir, "Dataset folder (Cornell layout)")->required();
  sub->add_option("--gripper", o->gripper, "Gripper geometry JSON");
  sub->add_option("--intrinsics", o->intrinsics, "Camera intrinsics JSON (default: the dataset's, else nominal Kinect)");
  sub->add_option("--range-model", o->range_model,
                  "Without intrinsics, read range depth through the intrinsics that flatten the table (table) or "
                  "the nominal Kinect ones (nominal)")
      ->check(CLI::IsMember({"table", "nominal"}));
  sub->add_option("--overlay-dir", o->overlay_dir, "Write overlays of the first few images here");
  sub->add_option("--overlay-background", o->overlay_background,
                  "Draw overlays on the colour image (rgb) or on a colour map of the height above the table, "
                  "cropped around the labels (height)")
      ->check(CLI::IsMember({"rgb", "height"}));
  sub->add_option("--overlays", o->overlays, "How many overlays");
  sub->add_option("--out", o->out, "Also write the JSON here");
  cmds.push_back({sub, [o]() {
                    RefineOptions opt;
                    if (!o->gripper.empty()) opt.gripper = LoadGripper(o->gripper);
                    Dataset ds = LoadDatasetVerbose(o->dir);
                    bool approximate = false;
                    nlohmann::json intrinsics_info;
                    const Intrinsics K = DatasetIntrinsics(ds, o->intrinsics, o->range_model, &approximate, &intrinsics_info);
                    int n = 0, fc_before = 0, fc_after = 0, refined = 0, metric_before = 0, metric_after = 0, skipped = 0;
                    std::vector<double> move_px, move_deg;
                    MetricOptions mo;
                    int drawn = 0;
                    for (const Sample& s : ds.samples) {
                      PreparedScene scene;
                      try {
                        scene = refine::PrepareScene(LoadSampleDepth(s), ds.depth_kind, K, opt, approximate);
                      } catch (const InputError& e) {
                        std::cerr << "warning: " << s.id << ": " << e.what() << "\n";
                        skipped += static_cast<int>(s.positives.size());
                        continue;
                      }
                      std::vector<GraspRect> rects;
                      std::vector<Corners> moved;
                      for (const auto& g : s.positives) {
                        const RefinedGrasp before = refine::MeasureInput(scene, g.rect, opt);
                        const RefinedGrasp after = refine::Refine(scene, g.rect, opt);
                        ++n;
                        fc_before += before.quality.force_closure && before.report.feasible;
                        fc_after += after.quality.force_closure;
                        metric_before += IsCorrectGrasp(g.rect, s.positives, mo);
                        metric_after += IsCorrectGrasp(after.rect, s.positives, mo);
                        if (after.report.refined) {
                          ++refined;
                          move_px.push_back(std::hypot(after.rect.x - g.rect.x, after.rect.y - g.rect.y));
                          move_deg.push_back(AngleDiffModPi(after.rect.theta, g.rect.theta) * 180 / M_PI);
                        }
                        rects.push_back(after.rect);
                        if (after.report.refined) moved.push_back(ToCorners(after.rect));
                      }
                      // Overlays of images where something was refined: labels in blue, the refined rectangles with
                      // their opening edges in green and plates in red.
                      // With --overlay-background height they are drawn on a colour map of the height above the
                      // table (derived from the depth alone), cropped around the labels.
                      if (!o->overlay_dir.empty() && drawn < o->overlays && !moved.empty()) {
                        const bool height = o->overlay_background == "height";
                        cv::Mat img = DrawOverlay(height ? HeightImage(scene.height_m) : ReadColor(s.rgb_path),
                                                  s.positives, {}, false);
                        for (const auto& c : moved) DrawRect(img, c, {0, 200, 0}, {0, 0, 255}, 2);
                        if (height) img = CropAround(img, s.positives, 40);
                        WriteImageAtomic(std::filesystem::path(o->overlay_dir) / (s.id + "_refined.png"), img);
                        ++drawn;
                      }
                    }
                    const auto p90 = [](std::vector<double> v) {
                      if (v.empty()) return std::nan("");
                      std::sort(v.begin(), v.end());
                      return v[static_cast<size_t>(0.9 * (v.size() - 1))];
                    };
                    nlohmann::json j = {{"dataset", o->dir},
                                        {"approximate_geometry", approximate},
                                        {"intrinsics", intrinsics_info},
                                        {"gripper", ToJson(opt.gripper)},
                                        {"rectangles", n},
                                        {"skipped_unusable_depth", skipped},
                                        {"force_closure_before", n ? static_cast<double>(fc_before) / n : 0.0},
                                        {"force_closure_after", n ? static_cast<double>(fc_after) / n : 0.0},
                                        {"refined_fraction", n ? static_cast<double>(refined) / n : 0.0},
                                        {"move_px_median", Median(move_px)},
                                        {"move_px_p90", p90(move_px)},
                                        {"move_deg_median", Median(move_deg)},
                                        {"move_deg_p90", p90(move_deg)},
                                        {"metric_0.25_before", n ? static_cast<double>(metric_before) / n : 0.0},
                                        {"metric_0.25_after", n ? static_cast<double>(metric_after) / n : 0.0}};
                    const std::string text = j.dump(1);
                    std::cout << text << "\n";
                    if (!o->out.empty()) WriteFileAtomic(o->out, text + "\n");
                    return 0;
                  }});
}

void AddBenchRefine(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts {
    int scenes = 20;
    uint64_t seed = 0;
    bool json = false;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = bench.add_subcommand(
      "refine", "Refiner against the Dex-Net 2.0 antipodal baseline on synthetic scenes with exact geometry");
  sub->add_option("--scenes", o->scenes, "Number of synthetic scenes")->check(CLI::Range(1, 2000));
  sub->add_option("--seed", o->seed, "Seed of the scenes and of the perturbations");
  sub->add_flag("--json", o->json, "Print JSON (the default prints it too)");
  sub->add_option("--out", o->out, "Also write the JSON here");
  cmds.push_back({sub, [o]() {
                    cv::setNumThreads(1);  // one core, as the target is stated
                    const sim::SynthOptions so;
                    RefineOptions ro;
                    ro.gripper = so.gripper;
                    refine::AntipodalBaselineOptions bo;
                    std::mt19937_64 rng(o->seed * 7919 + 1);
                    std::normal_distribution<double> n(0, 1);
                    MethodStats ref, base;
                    std::vector<double> ms_image_ref, ms_image_base;
                    using clock = std::chrono::steady_clock;
                    const auto ms_since = [](clock::time_point t) {
                      return std::chrono::duration<double, std::milli>(clock::now() - t).count();
                    };
                    for (int i = 0; i < o->scenes; ++i) {
                      const sim::SynthScene s = sim::GenerateScene("pcd" + std::to_string(5000 + i), o->seed * 1000003 + i, 100, so);
                      const sim::RenderedScene r = sim::RenderScene(s, so);
                      auto t0 = clock::now();
                      const PreparedScene ps = refine::PrepareScene(r.depth_m, DepthKind::kZ, s.intrinsics, ro);
                      ms_image_ref.push_back(ms_since(t0));
                      t0 = clock::now();
                      const auto bp = refine::PrepareAntipodalBaseline(ps.z_filled, s.intrinsics, bo);
                      ms_image_base.push_back(ms_since(t0));
                      for (const auto& obj : s.objects)
                        for (const auto& fam : obj.families) {
                          // A ground-truth grasp of the family, then a detector's errors.
                          const double t = std::uniform_real_distribution<double>(0, 1)(rng);
                          Eigen::Vector3d c = fam.center_from_m + t * (fam.center_to_m - fam.center_from_m);
                          Eigen::Vector3d axis = fam.closing_axis;
                          if (fam.type == sim::GraspFamily::Type::kRevolute) {
                            const double a = std::uniform_real_distribution<double>(0, M_PI)(rng);
                            axis = Eigen::Vector3d(std::cos(a), std::sin(a), 0);
                          }
                          Eigen::Vector3d top_c = c;
                          top_c.z() = fam.top_height_m;
                          GraspRect in = sim::ProjectGrasp(s, top_c, axis, fam.opening_m, so.gripper.plate_size_m);
                          in.x += 6 * n(rng);
                          in.y += 6 * n(rng);
                          in.theta = WrapAngle(in.theta + 12 * M_PI / 180 * n(rng));
                          in.w *= std::max(0.3, 1 + 0.2 * n(rng));
                          const double zg = so.gripper.GraspHeight(fam.top_height_m);
                          // Before: the perturbed grasp as it stands, closed from the full opening.
                          const sim::TableGrasp before = LiftToScene(s, in, zg, in.w);
                          const bool fc_before =
                              sim::ExactForceClosure(s, before, so.gripper, ro.friction_mu).force_closure;
                          const auto score = [&](MethodStats* m, const sim::TableGrasp& g, double ms) {
                            const auto fe = sim::NearestFamily(s, g);
                            const Eigen::Vector3d cam = s.table_from_camera.inverse() * g.center;
                            m->center_px.push_back(fe->center_m * s.intrinsics.fx / cam.z());
                            m->angle_deg.push_back(fe->angle_rad * 180 / M_PI);
                            m->width_mm.push_back(fe->width_m * 1000);
                            m->width_signed_mm.push_back((g.opening_m - s.objects[fe->object].families[fe->family].width_m) * 1000);
                            m->ms.push_back(ms);
                            m->fc_before += fc_before;
                            m->fc_after += sim::ExactForceClosure(s, g, so.gripper, ro.friction_mu).force_closure;
                            ++m->n;
                          };
                          // The refiner.
                          t0 = clock::now();
                          const RefinedGrasp rg = refine::Refine(ps, in, ro);
                          const double ms_ref = ms_since(t0);
                          sim::TableGrasp g;
                          g.center = s.table_from_camera * rg.grasp3d.center_m;
                          g.axis = s.table_from_camera.linear() * rg.grasp3d.closing_axis;
                          g.opening_m = rg.grasp3d.opening_mm / 1000;
                          score(&ref, g, ms_ref);
                          if (std::getenv("GRASP_BENCH_DEBUG")) {
                            const auto ex = sim::ExactForceClosure(s, g, so.gripper, ro.friction_mu);
                            const auto fe = sim::NearestFamily(s, g);
                            std::cerr << s.id << " " << obj.kind << (fam.type == sim::GraspFamily::Type::kRevolute ? " rev" : " par")
                                      << " w " << fam.width_m * 1000 << " fc " << ex.force_closure << " (" << ex.why
                                      << ") exact width " << ex.width_m * 1000 << " a1 " << ex.angle1_rad * 57.3 << " a2 "
                                      << ex.angle2_rad * 57.3 << " | ours open " << rg.grasp3d.opening_mm << " fc "
                                      << rg.quality.force_closure << " feas " << rg.report.feasible << " "
                                      << rg.report.infeasible_reason << " c_err_mm " << fe->center_m * 1000 << " ang "
                                      << fe->angle_rad * 57.3 << " z " << g.center.z() * 1000 << "\n";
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
                    nlohmann::json j = {{"scenes", o->scenes},
                                        {"seed", o->seed},
                                        {"perturbation", {{"center_px", 6}, {"angle_deg", 12}, {"opening_frac", 0.2}}},
                                        {"refiner", ref.Json(ms_image_ref)},
                                        {"baseline", base.Json(ms_image_base)}};
                    j["speedup_per_candidate"] = Median(base.ms) / Median(ref.ms);
                    const std::string text = j.dump(1);
                    std::cout << text << "\n";
                    if (!o->out.empty()) WriteFileAtomic(o->out, text + "\n");
                    return 0;
                  }});
}

}  // namespace grasp::app
