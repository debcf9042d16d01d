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

PreparedDetection PrepareDetection(const DetectRequest& o, const ModelDetectors& net,
                                   const std::function<void(const std::string&)>& note) {
  PreparedDetection d;
  d.choice = ChooseDetector(o.model, o.method, o.shipped_model, net.built);
  if (note) note(d.choice.note);
  const std::string& model = d.choice.model;
  DepthBlobOptions opt;
  if (o.opening_mm > 0) {
    if (o.intrinsics.empty()) throw InputError("--gripper-opening-mm needs --intrinsics");
    opt.focal_px = LoadIntrinsics(o.intrinsics).fx;
    opt.gripper_max_opening_m = o.opening_mm / 1000;
  }
  // One chain for every frame (detect_frame.h), with the same defaults whatever the input.
  FrameDetectOptions& fo = d.options;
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
  d.model_scale = "none: the depth-blob baseline";
  d.detect = model.empty() ? DepthBlobFrameDetector(opt)
                           : Need(net.frame, model)(model, fo.detector_threshold, &fo.model_px_per_m,
                                                    fo.detector_candidates, &d.model_scale);
  d.confidences = !model.empty();  // the baseline's scores are no confidences: no candidate flag
  d.threshold = o.threshold;
  return d;
}

ImagePredictions DetectOneFrame(const PreparedDetection& p, const std::string& id, const cv::Mat& bgr,
                                const cv::Mat& depth_m, const FrameCamera* camera,
                                const std::function<void(const std::string&)>& note) {
  const auto say = [&note](const std::string& s) {
    if (note) note(s);
  };
  const FrameDetectOptions& fo = p.options;
  const FrameDetection d = DetectFrame(p.detect, bgr, depth_m, camera, fo);
  say("scale: " + d.scale.how + (camera ? " (model " + p.model_scale + ")" : ""));
  if (d.objects)
    say("objects: " + d.objects->Summary() + (camera ? "" : " (through an assumed pinhole: no camera file)") + "; " +
        std::to_string(d.on_objects.size()) + " of " + std::to_string(d.detected.size()) + " detections on them" +
        (d.on_objects.empty() ? ": the detector's ranking kept" : ", those spanning one first"));
  else if (!camera && fo.find_objects)
    say("objects: not looked for without --camera: the detector's ranking kept");
  else if (fo.find_objects)
    say("objects: none found (" + d.no_objects + "): the detector's ranking kept");
  return FramePredictions(id, d, p.threshold, p.confidences);
}

Predictions DetectDatasetPrepared(const PreparedDetection& p, const Dataset& ds, std::vector<Warning>* warnings,
                                  std::string* note) {
  return DetectDataset(p.detect, ds, p.options, p.threshold, p.confidences, warnings, note);
}

DetectResult RunDetect(const DetectRequest& o, const ModelDetectors& net, const RequestHooks& hooks) {
  const auto note = [&hooks](const std::string& s) {
    if (hooks.note) hooks.note(s);
  };
  const PreparedDetection prepared = PrepareDetection(o, net, note);
  DetectResult result;
  Predictions& p = result.predictions;
  if (!o.dataset.empty()) {
    if (!o.rgb.empty() || !o.depth.empty()) throw InputError("give either --dataset or --rgb with --depth, not both");
    if (!o.camera.empty()) throw InputError("--camera is for one frame (--rgb with --depth), not --dataset");
    const Dataset ds = hooks.load_dataset ? hooks.load_dataset(o.dataset) : LoadDataset(o.dataset);
    std::string how;
    p = DetectDatasetPrepared(prepared, ds, &result.warnings, &how);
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
  const DetectionFrame frame = ReadDetectionFrame(o.rgb, o.depth, o.camera, id);
  if (!frame.depth_note.empty()) note(frame.depth_note);
  const std::optional<FrameCamera> camera = frame.Camera();
  p.images.push_back(DetectOneFrame(prepared, id, frame.bgr, frame.depth_m, camera ? &*camera : nullptr, note));
  if (!o.overlay.empty()) {
    std::vector<GraspRect> rects;
    for (const auto& g : p.images[0].grasps) rects.push_back(g.rect);
    WriteImageAtomic(o.overlay, DrawOverlay(frame.bgr, {}, rects));
  }
  return result;
}

std::optional<FrameCamera> DetectionFrame::Camera() const {
  if (!camera) return std::nullopt;
  return FrameCamera{camera->intrinsics, camera->depth_kind};
}

DetectionFrame ReadDetectionFrame(const std::string& rgb, const std::string& depth, const std::string& camera,
                                  const std::string& id) {
  DetectionFrame f;
  if (!camera.empty()) {
    const Frame frame = LoadFrame({id, depth, rgb, {}, camera});
    f.depth_note = "depth: " + frame.depth.Describe();
    f.bgr = frame.bgr;
    f.depth_m = frame.depth.depth_m;
    f.camera = frame.camera;
  } else {
    f.bgr = ReadColor(rgb);
    f.depth_m = ReadDepth(depth);
    if (f.bgr.size() != f.depth_m.size()) throw InputError(depth + ": depth size differs from " + rgb + "'s");
  }
  return f;
}

FrameDetector FrameDetectorFor(const std::string& method, const std::string& model,
                               const std::filesystem::path& shipped_model, const ModelDetectors& net, double threshold,
                               int candidates, double* px_per_m, std::string* scale_note) {
  if (method != "rem") return DepthBlobFrameDetector();
  const std::string path = model.empty() ? shipped_model.string() : model;
  return Need(net.frame, path)(path, threshold, px_per_m, candidates, scale_note);
}

}  // namespace grasp::pipeline
