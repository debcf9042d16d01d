#include <grasp/pipeline/refine_request.h>

#include <grasp/core/camera_file.h>
#include <grasp/core/camera_file_io.h>
#include <grasp/core/camera_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/refine/refiner.h>

namespace grasp::pipeline {

RefineResult RunRefine(const RefineRequest& o, const RequestHooks& hooks) {
  const auto note = [&hooks](const std::string& s) {
    if (hooks.note) hooks.note(s);
  };
  refine::RefineOptions opt;
  opt.friction_mu = o.mu;
  opt.grasp_set = !o.no_grasp_set;
  if (!o.gripper.empty()) opt.gripper = LoadGripper(o.gripper);
  RefineResult result;
  Predictions& p = result.refined;
  p = LoadPredictions(o.in);
  if (!o.dataset.empty()) {
    const Dataset ds = hooks.load_dataset ? hooks.load_dataset(o.dataset) : LoadDataset(o.dataset);
    const refine::DatasetRefineResult r = refine::RefineDatasetPredictions(ds, opt, {o.intrinsics, o.overlay_dir}, &p);
    if (!r.intrinsics.note.empty()) note(r.intrinsics.note);
    for (const auto& w : r.warnings) note("warning: " + w);
    result.counts = r.counts;
    return result;
  }
  if (o.depth.empty() || (o.intrinsics.empty() && o.camera.empty()))
    throw InputError("--depth and --camera (or --intrinsics) are required (or give --dataset)");
  if (!o.intrinsics.empty() && !o.camera.empty()) throw InputError("give --camera or --intrinsics, not both");
  if (p.images.size() != 1)
    throw InputError(o.in + ": with --depth the predictions must hold exactly one image (found " +
                     std::to_string(p.images.size()) + ")");
  Intrinsics K;
  cv::Mat depth;
  DepthKind kind = DepthKindFromString(o.depth_kind);
  bool approximate = kind == DepthKind::kRange;
  if (!o.camera.empty()) {
    const CameraFile camera = LoadCameraFile(o.camera);
    const DepthFrame f = ReadDepthFrame(o.depth, &camera);
    note("depth: " + f.Describe() + "; intrinsics " + ToString(camera.source));
    K = camera.intrinsics;
    depth = f.depth_m;
    kind = camera.depth_kind;
    approximate = camera.source == IntrinsicsSource::kNominal;
    p.camera = camera;
  } else {
    K = LoadIntrinsics(o.intrinsics);
    depth = ReadDepth(o.depth);
    CameraFile camera;
    camera.intrinsics = K;
    camera.depth_kind = kind;
    p.camera = camera;
  }
  p.gripper = opt.gripper;
  const refine::PreparedScene scene = refine::PrepareScene(depth, kind, K, opt, approximate);
  const auto rects = refine::RefineImagePredictions(scene, &p.images[0], opt, &result.counts);
  if (!o.overlay.empty()) {
    if (o.rgb.empty()) throw InputError("--overlay needs --rgb");
    WriteImageAtomic(o.overlay, DrawOverlay(ReadColor(o.rgb), {}, rects));
  }
  return result;
}

}  // namespace grasp::pipeline
