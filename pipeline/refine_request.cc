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

refine::RefineOptions RefineOptionsFor(const RefineRequest& o) {
  refine::RefineOptions opt;
  opt.friction_mu = o.mu;
  opt.grasp_set = !o.no_grasp_set;
  if (!o.gripper.empty()) opt.gripper = LoadGripper(o.gripper);
  return opt;
}

std::vector<GraspRect> RefineFrame(const cv::Mat& depth_m, const CameraFile& camera, bool approximate,
                                   const refine::RefineOptions& opt, ImagePredictions* image,
                                   refine::RefineCounts* counts) {
  const refine::PreparedScene scene =
      refine::PrepareScene(depth_m, camera.depth_kind, camera.intrinsics, opt, approximate);
  return refine::RefineImagePredictions(scene, image, opt, counts);
}

namespace {

// RunRefine's work once the options are read (the gripper file before the predictions, as it always was).
RefineResult RunRefineWith(const refine::RefineOptions& opt, Predictions input, const RefineRequest& o,
                           const RequestHooks& hooks) {
  const auto note = [&hooks](const std::string& s) {
    if (hooks.note) hooks.note(s);
  };
  RefineResult result;
  Predictions& p = result.refined;
  p = std::move(input);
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
  cv::Mat depth;
  bool approximate = false;
  const DepthKind given_kind = DepthKindFromString(o.depth_kind);  // checked with a camera file too, as before
  if (!o.camera.empty()) {
    const CameraFile camera = LoadCameraFile(o.camera);
    const DepthFrame f = ReadDepthFrame(o.depth, &camera);
    note("depth: " + f.Describe() + "; intrinsics " + ToString(camera.source));
    depth = f.depth_m;
    approximate = camera.source == IntrinsicsSource::kNominal;
    p.camera = camera;
  } else {
    CameraFile camera;
    camera.intrinsics = LoadIntrinsics(o.intrinsics);
    camera.depth_kind = given_kind;
    depth = ReadDepth(o.depth);
    approximate = camera.depth_kind == DepthKind::kRange;
    p.camera = camera;
  }
  p.gripper = opt.gripper;
  const auto rects = RefineFrame(depth, *p.camera, approximate, opt, &p.images[0], &result.counts);
  if (!o.overlay.empty()) {
    if (o.rgb.empty()) throw InputError("--overlay needs --rgb");
    WriteImageAtomic(o.overlay, DrawOverlay(ReadColor(o.rgb), {}, rects));
  }
  return result;
}

}  // namespace

RefineResult RunRefine(const RefineRequest& o, const RequestHooks& hooks) {
  const refine::RefineOptions opt = RefineOptionsFor(o);
  return RunRefineWith(opt, LoadPredictions(o.in), o, hooks);
}

RefineResult RunRefineOn(Predictions input, const RefineRequest& o, const RequestHooks& hooks) {
  return RunRefineWith(RefineOptionsFor(o), std::move(input), o, hooks);
}

}  // namespace grasp::pipeline
