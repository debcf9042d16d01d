#include <grasp/pipeline/detect_request.h>

#include <optional>
#include <regex>

#include <grasp/core/camera_io.h>
#include <grasp/core/frame_folder.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/text.h>
#include <grasp/detect/depth_blob_detector.h>
#include <grasp/detect/overlay.h>

namespace grasp::pipeline {

namespace {

template <typename F>
const F& Need(const F& f, const std::string& model) {
  if (!f) throw InputError("REM model " + model + ": this program has no network to run it");
  return f;
}

// The numbers of option `name`'s comma-separated `text`, each in [lo, hi] (InputError naming the option and the
// entry, `what` saying what an entry is).
std::vector<double> NumberList(const std::string& text, const std::string& name, const std::string& what, double lo,
                               double hi) {
  std::vector<double> out;
  for (const std::string& p : NonEmptyPieces(text, ',')) {
    double v = 0;
    if (!ParseWholeDouble(p, &v) || !(v >= lo && v <= hi))
      throw InputError(name + ": each " + what + " a number in [" + ShortNumber(lo) + ", " + ShortNumber(hi) +
                       "], got '" + p + "'");
    out.push_back(v);
  }
  return out;
}

}  // namespace

DetectorChoice ChooseDetector(const std::string& model, const std::string& method,
                              const std::filesystem::path& shipped_model, bool network_built) {
  if (!model.empty() && method == "depth-blob") throw InputError("--model and --method depth-blob exclude each other");
  DetectorChoice c{model, ""};
  if (model.empty() && method != "depth-blob") {
    if ((network_built || method == "rem") && std::filesystem::exists(shipped_model)) {
      c.model = shipped_model.string();
      c.note = "detector: the shipped REM model " + c.model + " (no --model given)";
    } else if (method == "rem") {
      throw InputError("--method rem: no model file at " + shipped_model.string() +
                       " (give --model, or --method depth-blob)");
    } else {
      c.note = "detector: the depth-blob baseline (no model file at " + shipped_model.string() + ")";
    }
  } else if (model.empty()) {
    c.note = "detector: the depth-blob baseline (--method depth-blob)";
  } else {
    c.note = "detector: REM model " + model;
  }
  return c;
}

std::string IdFromRgbPath(const std::filesystem::path& rgb) {
  const std::string stem = rgb.stem().string();
  static const std::regex kCornell(R"((pcd\d{4})r)");
  std::smatch m;
  if (std::regex_match(stem, m, kCornell)) return m[1].str();
  return stem;
}

DetectResult RunDetect(const DetectRequest& o, const ModelDetectors& net, const RequestHooks& hooks) {
  const auto note = [&hooks](const std::string& s) {
    if (hooks.note) hooks.note(s);
  };
  const DetectorChoice choice = ChooseDetector(o.model, o.method, o.shipped_model, net.built);
  note(choice.note);
  const std::string& model = choice.model;
  DepthBlobOptions opt;
  if (o.opening_mm > 0) {
    if (o.intrinsics.empty()) throw InputError("--gripper-opening-mm needs --intrinsics");
    opt.focal_px = LoadIntrinsics(o.intrinsics).fx;
    opt.gripper_max_opening_m = o.opening_mm / 1000;
  }
  // One chain for every frame (detect_frame.h), with the same defaults whatever the input.
  FrameDetectOptions fo;
  fo.find_objects = fo.objects_only = !o.all_detections;
  fo.detector_candidates = o.candidates, fo.keep = o.keep;
  if (!o.gripper.empty()) fo.max_opening_m = LoadGripper(o.gripper).max_opening_m;
  fo.depth_ranking = o.depth_ranking || !o.depth_weights.empty();
  if (!o.depth_weights.empty()) {
    const std::vector<double> w = NumberList(o.depth_weights, "--depth-weights", "weight", 0, 100);
    if (w.size() != 3)
      throw InputError("--depth-weights: three weights loose,off-centre,wide, got '" + o.depth_weights + "'");
    fo.depth.w_loose = w[0], fo.depth.w_centre = w[1], fo.depth.w_wide = w[2];
  }
  fo.scale = o.scale, fo.frame_px_per_m = o.px_per_m;  // exclusive: DetectFrame says so
  if (!o.pyramid.empty()) {
    fo.pyramid = NumberList(o.pyramid, "--pyramid", "factor", 0.1, 10);
    if (fo.pyramid.empty()) throw InputError("--pyramid: no factor in '" + o.pyramid + "'");
  }
  // The baseline measures the depth in the frame's own pixels: no learned scale to search for.
  if (model.empty() && o.pyramid.empty()) fo.pyramid = {1};
  std::string model_scale = "none: the depth-blob baseline";
  const FrameDetector detect = model.empty() ? DepthBlobFrameDetector(opt)
                                             : Need(net.frame, model)(model, fo.detector_threshold, &fo.model_px_per_m,
                                                                      fo.detector_candidates, &model_scale);
  const bool confidences = !model.empty();  // the baseline's scores are no confidences: no candidate flag
  DetectResult result;
  Predictions& p = result.predictions;
  if (!o.dataset.empty()) {
    if (!o.rgb.empty() || !o.depth.empty()) throw InputError("give either --dataset or --rgb with --depth, not both");
    if (!o.camera.empty()) throw InputError("--camera is for one frame (--rgb with --depth), not --dataset");
    const Dataset ds = hooks.load_dataset ? hooks.load_dataset(o.dataset) : LoadDataset(o.dataset);
    std::string how;
    p = DetectDataset(detect, ds, fo, o.threshold, confidences, &result.warnings, &how);
    note(how);
    if (!o.overlay_dir.empty())
      for (const Sample& s : ds.samples) {
        std::vector<GraspRect> rects;
        for (const auto& g : p.Find(s.id)->grasps) rects.push_back(g.rect);
        WriteImageAtomic(std::filesystem::path(o.overlay_dir) / (s.id + "_overlay.png"),
                         DrawOverlay(ReadColor(s.rgb_path), {}, rects));
      }
    return result;
  }
  if (o.rgb.empty() || o.depth.empty()) throw InputError("--rgb and --depth are both required (or give --dataset)");
  const std::string id = o.id.empty() ? IdFromRgbPath(o.rgb) : o.id;
  cv::Mat rgb, depth;
  std::optional<FrameCamera> camera;  // with a camera file: the frame undistorted, depth in its units
  if (!o.camera.empty()) {
    const Frame frame = LoadFrame({id, o.depth, o.rgb, {}, o.camera});
    note("depth: " + frame.depth.Describe());
    rgb = frame.bgr;
    depth = frame.depth.depth_m;
    camera = FrameCamera{frame.camera.intrinsics, frame.camera.depth_kind};
  } else {
    rgb = ReadColor(o.rgb);
    depth = ReadDepth(o.depth);
    if (rgb.size() != depth.size()) throw InputError(o.depth + ": depth size differs from " + o.rgb + "'s");
  }
  const FrameDetection d = DetectFrame(detect, rgb, depth, camera ? &*camera : nullptr, fo);
  note("scale: " + d.scale.how + (camera ? " (model " + model_scale + ")" : ""));
  if (d.objects)
    note("objects: " + d.objects->Summary() + (camera ? "" : " (through an assumed pinhole: no camera file)") + "; " +
         std::to_string(d.on_objects.size()) + " of " + std::to_string(d.detected.size()) + " detections on them" +
         (d.on_objects.empty() ? ": the detector's ranking kept" : ", those spanning one first"));
  else if (!camera && fo.find_objects)
    note("objects: not looked for without --camera: the detector's ranking kept");
  else if (fo.find_objects)
    note("objects: none found (" + d.no_objects + "): the detector's ranking kept");
  p.images.push_back(FramePredictions(id, d, o.threshold, confidences));
  if (!o.overlay.empty()) {
    std::vector<GraspRect> rects;
    for (const auto& g : p.images[0].grasps) rects.push_back(g.rect);
    WriteImageAtomic(o.overlay, DrawOverlay(rgb, {}, rects));
  }
  return result;
}

FrameDetector FrameDetectorFor(const std::string& method, const std::string& model,
                               const std::filesystem::path& shipped_model, const ModelDetectors& net, double threshold,
                               int candidates, double* px_per_m, std::string* scale_note) {
  if (method != "rem") return DepthBlobFrameDetector();
  const std::string path = model.empty() ? shipped_model.string() : model;
  return Need(net.frame, path)(path, threshold, px_per_m, candidates, scale_note);
}

}  // namespace grasp::pipeline
