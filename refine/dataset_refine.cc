#include <grasp/refine/dataset_refine.h>

#include <algorithm>
#include <sstream>

#include <grasp/core/camera_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/detect/overlay.h>
#include <grasp/refine/depth_geometry.h>

namespace grasp::refine {

Grasp3DRecord RecordOf(const RefinedGrasp& g, bool approximate) {
  Grasp3DRecord r;
  r.feasible = g.report.feasible;
  r.force_closure = g.quality.force_closure;
  r.approximate = approximate;
  r.infeasible_reason = g.report.infeasible_reason;
  r.pose = g.grasp3d;
  r.quality = g.quality;
  return r;
}

Grasp3DRecord UnusableDepthRecord(const std::string& why) {
  Grasp3DRecord r;
  r.infeasible_reason = "depth unusable: " + why;
  return r;
}

void StoreRefinement(const RefinedGrasp& r, bool approximate, PredictedGrasp* g) {
  const GraspRect in = g->rect;
  g->input = in;
  g->grasp3d = RecordOf(r, approximate);
  g->refine_report = r.report;
  g->rect = r.rect;
  g->rect.score = in.score;
}

std::string ToString(RangeModel m) { return m == RangeModel::kTable ? "table" : "nominal"; }

RangeModel RangeModelFromString(const std::string& s) {
  if (s == "table") return RangeModel::kTable;
  if (s == "nominal") return RangeModel::kNominal;
  throw InputError("range_model must be table or nominal (got " + s + ")");
}

DatasetIntrinsics ChooseDatasetIntrinsics(const Dataset& ds, const std::filesystem::path& path, RangeModel model) {
  DatasetIntrinsics d;
  d.approximate = ds.depth_kind != DepthKind::kZ;
  if (!path.empty()) {
    d.intrinsics = LoadIntrinsics(path);
    d.source.source = path.string();
  } else if (std::filesystem::exists(ds.root / "intrinsics.json")) {
    d.intrinsics = LoadIntrinsics(ds.root / "intrinsics.json");
    d.source.source = (ds.root / "intrinsics.json").string();
  } else if (ds.depth_kind == DepthKind::kRange && model == RangeModel::kTable && !ds.samples.empty()) {
    d.approximate = true;
    std::vector<cv::Mat> images;
    const size_t n = std::min<size_t>(8, ds.samples.size());
    for (size_t i = 0; i < n; ++i) images.push_back(LoadSampleDepth(ds.samples[i * ds.samples.size() / n]));
    const DatasetRangeIntrinsics est = EstimateDatasetRangeIntrinsics(images, Intrinsics::NominalKinect());
    d.intrinsics = est.intrinsics;
    std::vector<double> before, after, within_before, within_after;
    for (const auto& f : est.fits) {
      before.push_back(f.median_residual_before_m * 1000);
      after.push_back(f.median_residual_after_m * 1000);
      within_before.push_back(f.within_before);
      within_after.push_back(f.within_after);
    }
    IntrinsicsSource::Estimate e;
    e.images_fitted = est.fits.size();
    e.images_used = est.used;
    e.residual_mm_nominal = Median(before);
    e.residual_mm_estimated = Median(after);
    e.within_5mm_nominal = Median(within_before);
    e.within_5mm_estimated = Median(within_after);
    d.source.source = "estimated: the effective intrinsics under which the table is planar (approximate geometry)";
    d.source.estimate = e;
    std::ostringstream os;
    os << "note: no intrinsics given or found; estimated the range image's effective intrinsics from the "
          "table's planarity over "
       << est.used << " of " << est.fits.size() << " images: f = " << d.intrinsics.fx << ", cx = " << d.intrinsics.cx
       << ", cy = " << d.intrinsics.cy << " (table residual median " << e.residual_mm_nominal
       << " mm with nominal Kinect intrinsics, " << e.residual_mm_estimated
       << " mm with these): geometry and metric results are approximate";
    d.note = os.str();
  } else {
    d.intrinsics = Intrinsics::NominalKinect();
    d.approximate = true;
    d.source.source = "nominal Kinect (approximate geometry)";
    std::ostringstream os;
    os << "note: no intrinsics given or found; using nominal Kinect intrinsics (fx = " << d.intrinsics.fx
       << "): metric results are approximate";
    d.note = os.str();
  }
  return d;
}

std::vector<GraspRect> RefineImagePredictions(const PreparedScene& scene, ImagePredictions* im,
                                              const RefineOptions& opt, RefineCounts* counts) {
  std::vector<GraspRect> rects;
  for (auto& g : im->grasps) {
    const RefinedGrasp r = Refine(scene, g.rect, opt);
    StoreRefinement(r, scene.approximate, &g);
    rects.push_back(g.rect);
    ++counts->grasps;
    counts->force_closure += r.quality.force_closure;
  }
  return rects;
}

DatasetRefineResult RefineDatasetPredictions(const Dataset& ds, const RefineOptions& opt,
                                             const DatasetRefineOptions& dopt, Predictions* p) {
  DatasetRefineResult res;
  res.intrinsics = ChooseDatasetIntrinsics(ds, dopt.intrinsics, RangeModel::kTable);
  const Intrinsics& K = res.intrinsics.intrinsics;
  p->gripper = opt.gripper;
  for (auto& im : p->images) {
    const Sample* s = ds.Find(im.id);
    if (!s) throw InputError("predictions: image " + im.id + " is not in " + ds.root.string());
    PreparedScene scene;
    try {
      scene = PrepareScene(LoadSampleDepth(*s), ds.depth_kind, K, opt, res.intrinsics.approximate);
    } catch (const InputError& e) {  // this image's grasps are reported, the others go on
      res.warnings.push_back(im.id + ": " + e.what() + "; its grasps are not refined");
      for (auto& g : im.grasps) g.grasp3d = UnusableDepthRecord(e.what());
      res.counts.grasps += im.grasps.size();
      continue;
    }
    const auto rects = RefineImagePredictions(scene, &im, opt, &res.counts);
    if (!dopt.overlay_dir.empty())
      WriteImageAtomic(dopt.overlay_dir / (im.id + "_refined.png"),
                       DrawOverlay(ReadColor(s->rgb_path), s->positives, rects));
  }
  return res;
}

}  // namespace grasp::refine
