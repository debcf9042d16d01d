#include <grasp/pipeline/detect_frame.h>

#include <grasp/core/io_util.h>
#include <grasp/refine/depth_geometry.h>

namespace grasp::pipeline {

FrameDetection DetectFrame(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m, DepthKind kind,
                           const Intrinsics& K, const FrameDetectOptions& opt, const refine::PreparedScene* scene) {
  FrameDetection d;
  std::optional<refine::TablePlaneResult> table;
  if (scene) {
    table = scene->table;
  } else {
    try {
      table = refine::FitTablePlane(refine::ToZDepth(depth_m, kind, K), K);
    } catch (const InputError& e) {
      d.no_objects = e.what();
    }
  }
  if (opt.model_px_per_m > 0) {
    d.scale = ScaleForFrame(depth_m, K, opt.model_px_per_m, table ? &*table : nullptr);
  } else {
    if (table) d.scale = FrameScale(depth_m, K, &*table);  // for the spanning rule's opening in pixels
    d.scale.how = "the frame's own scale";
  }
  d.span = SpanRuleFor(opt.max_opening_m, d.scale.frame_px_per_m.value_or(0), opt.span_margin_px);
  d.detected = DetectAtScale(detect, bgr, depth_m, d.scale.factor);
  const auto kept = [&opt](std::vector<GraspRect> r) {
    if (opt.keep > 0 && static_cast<int>(r.size()) > opt.keep) r.resize(opt.keep);
    return r;
  };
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
  d.on_objects = OnObjects(d.detected, *d.objects, d.span);
  if (opt.objects_only && !d.on_objects.empty()) d.ranked = kept(d.on_objects);
  return d;
}

FrameDetector DepthBlobFrameDetector(const DepthBlobOptions& opt) {
  return [opt](const cv::Mat&, const cv::Mat& depth) { return DetectDepthBlobs(depth, opt).grasps; };
}

}  // namespace grasp::pipeline
