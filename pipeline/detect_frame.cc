#include <grasp/pipeline/detect_frame.h>

#include <algorithm>

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/text.h>
#include <grasp/core/camera_io.h>
#include <grasp/refine/depth_geometry.h>

namespace grasp::pipeline {

namespace {

// The factor `--scale` or `--px-per-m` gives (with `how` said), else none.
std::optional<double> GivenScale(const FrameDetectOptions& opt, std::string* how) {
  if (opt.scale > 0 && opt.frame_px_per_m > 0) throw InputError("--scale and --px-per-m exclude each other");
  if (opt.scale > 0) {
    *how = "--scale " + ShortNumber(opt.scale);
    return opt.scale;
  }
  if (opt.frame_px_per_m > 0) {
    if (!(opt.model_px_per_m > 0))
      throw InputError("--px-per-m: the model records no training scale (grasp model --set-scale records one)");
    *how = "--px-per-m " + ShortNumber(opt.frame_px_per_m) + " against the model's " + ShortNumber(opt.model_px_per_m) +
           " (factor " + ShortNumber(opt.model_px_per_m / opt.frame_px_per_m) + ")";
    return opt.model_px_per_m / opt.frame_px_per_m;
  }
  return std::nullopt;
}

}  // namespace

FrameDetection DetectFrame(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                           const FrameCamera* camera, const FrameDetectOptions& opt, const refine::PreparedScene* scene,
                           const FrameCamera* geometry) {
  FrameDetection d;
  const auto kept = [&opt](std::vector<GraspRect> r) {
    if (opt.keep > 0 && static_cast<int>(r.size()) > opt.keep) r.resize(opt.keep);
    return r;
  };
  // A dataset's pinhole is for its frames' size: a frame of another size has none.
  if (!camera && geometry && geometry->K.width == depth_m.cols && geometry->K.height == depth_m.rows) camera = geometry;
  if (!camera) {
    d.span = SpanRuleFor(0, 0, opt.span_margin_px);
    if (const auto f = GivenScale(opt, &d.scale.how)) {
      d.scale.factor = *f;
      d.detected = DetectAtScale(detect, bgr, depth_m, *f);
    } else if (opt.pyramid.size() > 1) {
      const double side = std::max(depth_m.cols, depth_m.rows);
      std::vector<double> levels;
      for (double f : opt.pyramid)
        if (f * side <= opt.pyramid_max_side_px) levels.push_back(f);
      if (levels.empty()) levels = {*std::min_element(opt.pyramid.begin(), opt.pyramid.end())};
      d.detected =
          DetectPyramid(detect, bgr, depth_m, levels, opt.detector_candidates, opt.pyramid_prior, &d.scale.factor);
      d.scale.how = "no camera file: the pyramid's level of the most confident detection (factor " +
                    ShortNumber(d.scale.factor) + ")";
      if (levels.size() < opt.pyramid.size())
        d.scale.how += "; " + std::to_string(opt.pyramid.size() - levels.size()) + " level(s) past " +
                       std::to_string(opt.pyramid_max_side_px) + " px left out";
    } else {
      d.scale.factor = opt.pyramid.empty() ? 1.0 : opt.pyramid[0];
      d.scale.how = "no camera file: the frame as it comes (factor " + ShortNumber(d.scale.factor) + ")";
      d.detected = DetectAtScale(detect, bgr, depth_m, d.scale.factor);
    }
    d.ranked = kept(d.detected);
    d.no_objects = "no camera file";
    return d;
  }
  const Intrinsics& K = camera->K;
  const DepthKind kind = camera->kind == DepthKind::kUnknown ? DepthKind::kZ : camera->kind;
  const bool has_depth = !depth_m.empty() && cv::countNonZero(depth_m > 0) > 0;
  std::optional<refine::TablePlaneResult> table;
  if (scene) {
    table = scene->table;
  } else if (!has_depth) {
    d.no_objects = "the frame has no depth";
  } else {
    try {
      table = refine::FitTablePlane(refine::ToZDepth(depth_m, kind, K), K);
    } catch (const InputError& e) {
      d.no_objects = e.what();
    }
  }
  if (const auto f = GivenScale(opt, &d.scale.how)) {
    const std::string how = d.scale.how;
    if (table) d.scale = FrameScale(depth_m, K, &*table);  // for the spanning rule's opening in pixels
    d.scale.factor = *f;
    d.scale.how = how + (camera != geometry ? " (instead of the camera's)" : "");
  } else if (opt.model_px_per_m > 0 && camera != geometry) {
    d.scale = ScaleForFrame(depth_m, K, opt.model_px_per_m, table ? &*table : nullptr);
  } else {
    if (table) d.scale = FrameScale(depth_m, K, &*table);  // for the spanning rule's opening in pixels
    d.scale.how = camera == geometry ? "the dataset's frames as they come (factor 1)" : "the frame's own scale";
  }
  d.span = SpanRuleFor(opt.max_opening_m, d.scale.frame_px_per_m.value_or(0), opt.span_margin_px);
  d.detected = DetectAtScale(detect, bgr, depth_m, d.scale.factor);
  d.ranked = kept(d.detected);
  if (!opt.find_objects && !opt.objects_only) return d;
  if (scene) {
    d.objects = refine::SegmentTabletop(scene->height_m, depth_m > 0, K, scene->table.plane, opt.tabletop);
  } else if (table) {
    try {
      d.objects = SegmentFrame(depth_m, kind, K, opt.tabletop, &*table);
    } catch (const InputError& e) {
      d.no_objects = e.what();
    }
  }
  if (!d.objects) return d;
  d.on_objects =
      OnObjects(opt.depth_ranking ? SortByDepth(d.detected, *d.objects, opt.depth) : d.detected, *d.objects, d.span);
  if (opt.objects_only && !d.on_objects.empty()) {
    d.ranked = kept(d.on_objects);
    if (opt.depth_ranking)
      for (const GraspRect& g : d.ranked) {
        d.ranked_depth.push_back(MeasureOnObject(g, *d.objects, opt.depth));
        d.ranked_depth.back().spans = SpansObject(g, *d.objects, d.ranked_depth.back().label, d.span);
      }
  }
  return d;
}

ImagePredictions FramePredictions(const std::string& id, const FrameDetection& d, double threshold,
                                  bool scores_are_confidences) {
  ImagePredictions p = RankedPredictions(id, d.ranked, threshold);
  for (size_t i = 0; i < d.ranked_depth.size() && i < p.grasps.size(); ++i) {
    const DepthFeatures& f = d.ranked_depth[i];
    p.grasps[i].depth_rank = DepthRankRecord{f.label, f.spans, f.extent_px, f.offset_px, f.narrowest_px, f.score};
  }
  if (!scores_are_confidences)
    for (PredictedGrasp& g : p.grasps) g.candidate.reset();
  return p;
}

std::optional<FrameCamera> DatasetGeometry(const Dataset& ds, std::string* note) {
  const std::filesystem::path file = ds.root / "intrinsics.json";
  if (!std::filesystem::exists(file)) {
    if (note) *note = "no intrinsics.json in " + ds.root.string() + ": the detector's ranking kept";
    return std::nullopt;
  }
  if (note) *note = "objects found through " + file.string();
  return FrameCamera{LoadIntrinsics(file), ds.depth_kind == DepthKind::kUnknown ? DepthKind::kZ : ds.depth_kind};
}

ImagePredictions DetectSample(const FrameDetector& detect, const Sample& s, const std::optional<FrameCamera>& geometry,
                              const FrameDetectOptions& opt, double threshold, bool scores_are_confidences) {
  const cv::Mat depth = LoadSampleDepth(s);
  const FrameDetection d =
      DetectFrame(detect, ReadColor(s.rgb_path), depth, nullptr, opt, nullptr, geometry ? &*geometry : nullptr);
  return FramePredictions(s.id, d, threshold, scores_are_confidences);
}

Predictions DetectDataset(const FrameDetector& detect, const Dataset& ds, const FrameDetectOptions& opt,
                          double threshold, bool scores_are_confidences, std::vector<Warning>* warnings,
                          std::string* note) {
  Predictions p;
  std::string objects;
  const std::optional<FrameCamera> geometry = DatasetGeometry(ds, &objects);
  if (note) {
    std::string levels;
    for (double f : opt.pyramid) levels += (levels.empty() ? "" : ",") + ShortNumber(f);
    const std::string how = opt.scale > 0 || opt.frame_px_per_m > 0 ? "as given (--scale or --px-per-m)"
                            : geometry                              ? "every frame as it comes (the dataset's camera)"
                            : opt.pyramid.size() > 1                ? "each frame searched at the factors " + levels
                                                                    : "every frame at the factor " + levels;
    *note = "scale: " + how + "; " + objects;
  }
  for (const Sample& s : ds.samples) {
    try {
      p.images.push_back(DetectSample(detect, s, geometry, opt, threshold, scores_are_confidences));
    } catch (const InputError& e) {
      if (warnings) warnings->push_back({"", 0, std::string(e.what()) + " (no prediction for " + s.id + ")"});
      p.images.push_back({});
      p.images.back().id = s.id;
    }
  }
  return p;
}

FrameDetector DepthBlobFrameDetector(const DepthBlobOptions& opt) {
  return [opt](const cv::Mat&, const cv::Mat& depth) { return DetectDepthBlobs(depth, opt).grasps; };
}

}  // namespace grasp::pipeline
