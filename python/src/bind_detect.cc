// grasp.Grasp, grasp.ImagePredictions, grasp.Predictions (the predictions format, docs/formats.md), grasp.Detector
// (the one detection chain, pipeline/detect_frame.h, loaded once) and grasp.detect (`grasp detect` itself), and
// the Cornell rectangle metric's pieces.
#include <cmath>
#include <cstdio>

#include <pybind11/stl.h>

#include "python/src/bindings.h"
#include "python/src/convert.h"
#include <grasp/core/json_io.h>
#include <grasp/core/math.h>
#include <grasp/core/text.h>
#include <grasp/detect/metric.h>
#include <grasp/detect/polygon.h>
#include <grasp/detect/grasp_record_io.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/pipeline/detect_request.h>

namespace grasp::python {

namespace {

nlohmann::json GraspJson(const PredictedGrasp& g) {
  Predictions p;
  p.images.push_back({"", {g}, ""});
  return ToJson(p)["images"][0]["grasps"][0];
}

nlohmann::json ImageJson(const ImagePredictions& im) {
  Predictions p;
  p.images.push_back(im);
  return ToJson(p)["images"][0];
}

Predictions PredictionsFromDict(py::handle d, const std::string& where) {
  return PredictionsFromJson(FromPython(d, where), JsonPlace(where));
}

py::array CornersArray(const Corners& c) {
  py::array_t<double> a({4, 2});
  auto r = a.mutable_unchecked<2>();
  for (int i = 0; i < 4; ++i) r(i, 0) = c[i].x(), r(i, 1) = c[i].y();
  return a;
}

Corners CornersFrom(py::handle h, const std::string& where) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(h);
  if (!a || a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 2)
    throw InputError(where + ": expected 4x2 corners (x, y per row)");
  Corners c;
  for (int i = 0; i < 4; ++i) c[i] = {a.at(i, 0), a.at(i, 1)};
  return c;
}

// A rectangle given as a Grasp, or as 4x2 corners.
GraspRect RectFrom(py::handle h, const std::string& where) {
  if (py::isinstance<PredictedGrasp>(h)) return h.cast<const PredictedGrasp&>().rect;
  return FromCorners(CornersFrom(h, where));
}

std::vector<LabelledGrasp> TruthFrom(py::handle h) {
  std::vector<LabelledGrasp> out;
  size_t i = 0;
  for (auto e : py::reinterpret_borrow<py::iterable>(h)) {
    if (py::isinstance<PredictedGrasp>(e))
      out.push_back(MakeLabelled(e.cast<const PredictedGrasp&>().rect));
    else
      out.push_back(MakeLabelled(CornersFrom(e, "truth[" + std::to_string(i) + "]")));
    ++i;
  }
  return out;
}

std::string GraspRepr(const PredictedGrasp& g) {
  std::string s = "Grasp(x=" + ShortNumber(g.rect.x) + ", y=" + ShortNumber(g.rect.y) +
                  ", theta=" + ShortNumber(g.rect.theta) + ", w=" + ShortNumber(g.rect.w) +
                  ", h=" + ShortNumber(g.rect.h) + ", score=" + ShortNumber(g.rect.score);
  if (g.candidate) s += std::string(", candidate=") + (*g.candidate ? "True" : "False");
  if (g.grasp3d) {
    s += std::string(", force_closure=") + (g.grasp3d->force_closure ? "True" : "False");
    if (g.grasp3d->pose) s += ", opening_mm=" + ShortNumber(g.grasp3d->pose->opening_mm);
  }
  return s + ")";
}

py::array Vec3(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  auto r = a.mutable_unchecked<1>();
  for (int i = 0; i < 3; ++i) r(i) = v[i];
  return a;
}

// The request of `grasp detect` from the keyword arguments of grasp.Detector / grasp.detect, by the options' names.
pipeline::DetectRequest DetectRequestFrom(py::object model, const std::string& method, double threshold, int candidates,
                                          int keep, py::object gripper, bool all_detections, bool depth_ranking,
                                          py::object depth_weights, double scale, double px_per_m, py::object pyramid,
                                          py::object intrinsics, double gripper_opening_mm) {
  pipeline::DetectRequest r;
  r.model = PathArg(model);
  r.method = method;
  r.threshold = threshold;
  r.candidates = candidates;
  r.keep = keep;
  r.gripper = PathArg(gripper);
  r.all_detections = all_detections;
  r.depth_ranking = depth_ranking;
  // A list of numbers as the option's comma-separated text, each written with every digit (%.17g) so that the
  // command's parser reads back the same doubles.
  const auto list_text = [](py::object o, const std::string& name) -> std::string {
    if (o.is_none()) return {};
    if (py::isinstance<py::str>(o)) return o.cast<std::string>();
    std::string s;
    for (auto e : py::reinterpret_borrow<py::iterable>(o)) {
      if (py::isinstance<py::bool_>(e) || !py::hasattr(e, "__float__"))
        throw InputError(name + ": a list of numbers, or their comma-separated text");
      char buf[32];
      std::snprintf(buf, sizeof buf, "%.17g", py::float_(py::reinterpret_borrow<py::object>(e)).cast<double>());
      s += (s.empty() ? "" : ",") + std::string(buf);
    }
    return s;
  };
  r.depth_weights = list_text(depth_weights, "depth_weights");
  r.scale = scale;
  r.px_per_m = px_per_m;
  r.pyramid = list_text(pyramid, "pyramid");
  r.intrinsics = PathArg(intrinsics);
  r.opening_mm = gripper_opening_mm;
  py::object data = py::module_::import("grasp").attr("data_dir")();
  r.shipped_model = std::filesystem::path(PathArg(data)) / "models" / "rem" / "model.pt";
  return r;
}

// The keywords checked as grasp detect checks its options (apps/cmd_detect.cc: the same ranges; 0 for scale and
// px_per_m: not given).
void CheckDetectKeywords(const std::string& method, double threshold, int candidates, int keep, double scale,
                         double px_per_m, double opening_mm) {
  if (!method.empty() && method != "rem" && method != "depth-blob")
    throw InputError("method: rem or depth-blob, got '" + method + "'");
  CheckNumber(threshold, NumberRange::Closed(0, 1), "threshold");
  CheckNumber(candidates, NumberRange::Closed(1, 1000), "candidates");
  CheckNumber(keep, NumberRange::Closed(0, 1000), "keep");
  if (scale != 0) CheckNumber(scale, NumberRange::Closed(0.1, 10), "scale");
  if (px_per_m != 0) CheckNumber(px_per_m, NumberRange::Closed(1, 1e6), "px_per_m");
  CheckNumber(opening_mm, NumberRange::NonNegative(500), "gripper_opening_mm");
}

std::optional<pipeline::FrameCamera> FrameCam(const CameraFile* c) {
  if (!c) return std::nullopt;
  return pipeline::FrameCamera{c->intrinsics, c->depth_kind};
}

}  // namespace

void BindDetect(py::module_& m) {
  py::class_<PredictedGrasp>(m, "Grasp",
                             "A grasp rectangle of the predictions format: centre (x, y) in pixels, theta the closing "
                             "direction's angle from +x counter-clockwise on screen (radians, [0, pi)), w the "
                             "opening along it, h the jaw size, score; after refinement its grasp3d.")
      .def(py::init([](double x, double y, double theta, double w, double h, double score) {
             PredictedGrasp g;
             g.rect = {x, y, WrapAngle(theta), w, h, score};
             return g;
           }),
           py::arg("x"), py::arg("y"), py::arg("theta"), py::arg("w"), py::arg("h"), py::arg("score") = 1.0)
      .def_static(
          "from_corners",
          [](py::handle c, double score) {
            PredictedGrasp g;
            g.rect = FromCorners(CornersFrom(c, "corners"));
            g.rect.score = score;
            return g;
          },
          py::arg("corners"), py::arg("score") = 1.0, "From Cornell's four corners (4x2, c0->c1 closing).")
      .def_property_readonly("x", [](const PredictedGrasp& g) { return g.rect.x; })
      .def_property_readonly("y", [](const PredictedGrasp& g) { return g.rect.y; })
      .def_property_readonly("theta", [](const PredictedGrasp& g) { return g.rect.theta; })
      .def_property_readonly("w", [](const PredictedGrasp& g) { return g.rect.w; })
      .def_property_readonly("h", [](const PredictedGrasp& g) { return g.rect.h; })
      .def_property_readonly("score", [](const PredictedGrasp& g) { return g.rect.score; })
      .def_readonly("candidate", &PredictedGrasp::candidate, "The detector's score reached its threshold (or None)")
      .def_property_readonly(
          "corners", [](const PredictedGrasp& g) { return CornersArray(ToCorners(g.rect)); },
          "4x2 corners in Cornell's order (c0 -> c1 along the closing direction)")
      .def_property_readonly(
          "grasp3d", [](const PredictedGrasp& g) -> std::optional<Grasp3DRecord> { return g.grasp3d; },
          "The refiner's 3-D grasp (grasp.Grasp3D), or None before refinement")
      .def_property_readonly(
          "input",
          [](const PredictedGrasp& g) -> py::object {
            if (!g.input) return py::none();
            PredictedGrasp in;
            in.rect = *g.input;
            return py::cast(in);
          },
          "The rectangle before refinement (a Grasp), or None")
      .def_property_readonly(
          "refine_report",
          [](const PredictedGrasp& g) -> py::object {
            return g.refine_report ? ToPython(GraspJson(g)["refine_report"]) : py::none();
          },
          "The refiner's report (a dict, as in the file), or None")
      .def_property_readonly(
          "depth_rank",
          [](const PredictedGrasp& g) -> py::object {
            return g.depth_rank ? ToPython(GraspJson(g)["depth_rank"]) : py::none();
          },
          "What the depth ranking measured (a dict), or None")
      .def(
          "to_dict", [](const PredictedGrasp& g) { return ToPython(GraspJson(g)); },
          "The grasp's object in the predictions format.")
      .def("__repr__", &GraspRepr);

  py::class_<Grasp3DRecord>(m, "Grasp3D",
                            "A refined grasp in 3-D (camera frame, OpenCV axes, metres; widths in millimetres): "
                            "feasible, force_closure, the pose and its quality.")
      .def_readonly("feasible", &Grasp3DRecord::feasible)
      .def_readonly("force_closure", &Grasp3DRecord::force_closure)
      .def_readonly("approximate", &Grasp3DRecord::approximate,
                    "Refined on approximate geometry: not to be planned (grasp.plan rejects it)")
      .def_readonly("infeasible_reason", &Grasp3DRecord::infeasible_reason)
      .def_property_readonly("has_pose", [](const Grasp3DRecord& r) { return r.pose.has_value(); })
      .def_property_readonly(
          "center_m",
          [](const Grasp3DRecord& r) -> py::object { return r.pose ? py::object(Vec3(r.pose->center_m)) : py::none(); })
      .def_property_readonly("contact1_m",
                             [](const Grasp3DRecord& r) -> py::object {
                               return r.pose ? py::object(Vec3(r.pose->contact1_m)) : py::none();
                             })
      .def_property_readonly("contact2_m",
                             [](const Grasp3DRecord& r) -> py::object {
                               return r.pose ? py::object(Vec3(r.pose->contact2_m)) : py::none();
                             })
      .def_property_readonly("closing_axis",
                             [](const Grasp3DRecord& r) -> py::object {
                               return r.pose ? py::object(Vec3(r.pose->closing_axis)) : py::none();
                             })
      .def_property_readonly(
          "approach",
          [](const Grasp3DRecord& r) -> py::object { return r.pose ? py::object(Vec3(r.pose->approach)) : py::none(); })
      .def_property_readonly("opening_mm",
                             [](const Grasp3DRecord& r) -> py::object {
                               return r.pose ? py::object(py::float_(r.pose->opening_mm)) : py::none();
                             })
      .def_property_readonly("grasp_height_mm",
                             [](const Grasp3DRecord& r) -> py::object {
                               return r.pose ? py::object(py::float_(r.pose->grasp_height_mm)) : py::none();
                             })
      .def_property_readonly("quality",
                             [](const Grasp3DRecord& r) -> py::object {
                               const nlohmann::json j = ToJson(r);
                               return j.contains("quality") ? ToPython(j["quality"]) : py::none();
                             })
      .def("to_dict", [](const Grasp3DRecord& r) { return ToPython(ToJson(r)); })
      .def("__repr__", [](const Grasp3DRecord& r) {
        std::string s = std::string("Grasp3D(feasible=") + (r.feasible ? "True" : "False") +
                        ", force_closure=" + (r.force_closure ? "True" : "False");
        if (r.pose) s += ", opening_mm=" + ShortNumber(r.pose->opening_mm);
        if (!r.infeasible_reason.empty()) s += ", reason='" + r.infeasible_reason + "'";
        return s + ")";
      });

  py::class_<ImagePredictions>(m, "ImagePredictions", "One image's grasps, best first.")
      .def(py::init([](const std::string& id, const std::vector<PredictedGrasp>& grasps) {
             return ImagePredictions{id, grasps, ""};
           }),
           py::arg("id"), py::arg("grasps") = std::vector<PredictedGrasp>{})
      .def_readonly("id", &ImagePredictions::id)
      .def_readonly("grasps", &ImagePredictions::grasps)
      .def("__len__", [](const ImagePredictions& im) { return im.grasps.size(); })
      .def("__getitem__", [](const ImagePredictions& im, py::ssize_t i) { return Item(im.grasps, i, "grasp"); })
      .def("to_dict", [](const ImagePredictions& im) { return ToPython(ImageJson(im)); })
      .def("__repr__", [](const ImagePredictions& im) {
        return "ImagePredictions(id='" + im.id + "', " + std::to_string(im.grasps.size()) + " grasps)";
      });

  py::class_<Predictions>(m, "Predictions",
                          "A predictions file (grasp-predictions/1): images of ranked grasps and, after refinement, "
                          "the gripper and camera they were refined for.")
      .def(py::init([](const std::vector<ImagePredictions>& images) {
             Predictions p;
             p.images = images;
             return p;
           }),
           py::arg("images") = std::vector<ImagePredictions>{})
      .def_static(
          "from_dict", [](py::handle d) { return PredictionsFromDict(d, "predictions"); }, py::arg("d"))
      .def_readonly("images", &Predictions::images)
      .def_readonly("gripper", &Predictions::gripper)
      .def_readonly("camera", &Predictions::camera)
      .def(
          "find",
          [](const Predictions& p, const std::string& id) -> py::object {
            const ImagePredictions* im = p.Find(id);
            return im ? py::cast(*im) : py::none();
          },
          py::arg("id"), "The image of this id, or None")
      .def("__len__", [](const Predictions& p) { return p.images.size(); })
      .def(
          "to_dict", [](const Predictions& p) { return ToPython(ToJson(p)); },
          "The file's JSON document (what grasp detect/refine write).")
      .def(
          "save", [](const Predictions& p, py::object path) { SavePredictions(PathArg(path), p); }, py::arg("path"),
          "Writes the file atomically (as the commands do).")
      .def("__repr__", [](const Predictions& p) {
        size_t n = 0;
        for (const auto& im : p.images) n += im.grasps.size();
        return "Predictions(" + std::to_string(p.images.size()) + " images, " + std::to_string(n) + " grasps" +
               (p.gripper ? ", refined" : "") + ")";
      });
  m.def(
      "load_predictions", [](py::object path) { return LoadPredictions(PathArg(path)); }, py::arg("path"),
      "Reads a predictions file; grasp.InputError names the file and the JSON pointer of a bad value.");

  py::class_<PyDetector, std::shared_ptr<PyDetector>>(
      m, "Detector",
      "A detector loaded once, run on frames through the one detection chain every command runs (docs/detection.md):"
      " with a camera the frame searched at the model's training scale and the detections on the table's objects "
      "first, those spanning one first; without one the detector's ranking, the frame searched at the pyramid's "
      "factors. The keywords are grasp detect's options by the same names, with the same defaults.")
      .def(py::init([](py::object model, const std::string& method, double threshold, int candidates, int keep,
                       py::object gripper, bool all_detections, bool depth_ranking, py::object depth_weights,
                       double scale, double px_per_m, py::object pyramid, py::object intrinsics,
                       double gripper_opening_mm) {
             CheckDetectKeywords(method, threshold, candidates, keep, scale, px_per_m, gripper_opening_mm);
             const pipeline::DetectRequest r =
                 DetectRequestFrom(model, method, threshold, candidates, keep, gripper, all_detections, depth_ranking,
                                   depth_weights, scale, px_per_m, pyramid, intrinsics, gripper_opening_mm);
             const pipeline::ModelDetectors net = NetworkDetectors();
             auto d = std::make_shared<PyDetector>();
             d->prepared = WithoutGil([&] { return pipeline::PrepareDetection(r, net); });
             return d;
           }),
           py::arg("model") = py::none(), py::arg("method") = "", py::arg("threshold") = 0.25,
           py::arg("candidates") = pipeline::FrameDetectOptions{}.detector_candidates,
           py::arg("keep") = pipeline::FrameDetectOptions{}.keep, py::arg("gripper") = py::none(),
           py::arg("all_detections") = false, py::arg("depth_ranking") = false, py::arg("depth_weights") = py::none(),
           py::arg("scale") = 0.0, py::arg("px_per_m") = 0.0, py::arg("pyramid") = py::none(),
           py::arg("intrinsics") = py::none(), py::arg("gripper_opening_mm") = 0.0)
      .def_property_readonly(
          "description", [](const PyDetector& d) { return d.prepared.choice.note; }, "Which detector, and why")
      .def_property_readonly(
          "model", [](const PyDetector& d) { return d.prepared.choice.model; },
          "The REM model file run ('' for the depth-blob baseline)")
      .def_property_readonly("model_scale", [](const PyDetector& d) { return d.prepared.model_scale; })
      .def(
          "detect",
          [](const PyDetector& d, py::handle bgr, py::handle depth, const CameraFile* camera, const std::string& id) {
            py::object keep_bgr, keep_depth;
            const cv::Mat b = ColourView(bgr, "bgr", &keep_bgr), z = DepthView(depth, "depth", &keep_depth);
            CheckFrameSizes(&b, z, camera);
            const std::optional<pipeline::FrameCamera> cam = FrameCam(camera);
            return WithoutGilLogging([&](const Note& note) {
              return pipeline::DetectOneFrame(d.prepared, id, b, z, cam ? &*cam : nullptr, note);
            });
          },
          py::arg("bgr"), py::arg("depth"), py::arg("camera") = py::none(), py::arg("id") = "frame",
          "Detects on one frame: bgr HxWx3 uint8, depth HxW float32 metres (as grasp.load_frame reads them), the "
          "frame's camera when it has one. Returns its ImagePredictions (the kept grasps, best first).")
      .def(
          "detect_frame",
          [](const PyDetector& d, const pipeline::DetectionFrame& f, const std::string& id) {
            const std::optional<pipeline::FrameCamera> cam = f.Camera();
            return WithoutGilLogging([&](const Note& note) {
              return pipeline::DetectOneFrame(d.prepared, id, f.bgr, f.depth_m, cam ? &*cam : nullptr, note);
            });
          },
          py::arg("frame"), py::arg("id") = "frame", "Detects on a grasp.Frame (with its camera, when it has one).")
      .def(
          "detect_dataset",
          [](const PyDetector& d, const Dataset& ds) {
            return WithoutGilLogging([&](const Note& note) {
              std::vector<Warning> warnings;
              std::string how;
              Predictions p = pipeline::DetectDatasetPrepared(d.prepared, ds, &warnings, &how);
              note(how);
              for (const auto& w : warnings) note("warning: " + w.ToString());
              return p;
            });
          },
          py::arg("dataset"), "Every sample of a dataset, as `grasp detect --dataset`.")
      .def(
          "detect_sample",
          [](const PyDetector& d, const Dataset& ds, const Sample& s) {
            return WithoutGil([&] {
              const std::optional<pipeline::FrameCamera> geometry = pipeline::DatasetGeometry(ds);
              return pipeline::DetectSample(d.prepared.detect, s, geometry, d.prepared.options, d.prepared.threshold,
                                            d.prepared.confidences);
            });
          },
          py::arg("dataset"), py::arg("sample"), "One sample of a dataset, as `grasp detect --dataset` does it.")
      .def("__repr__", [](const PyDetector& d) { return "Detector(" + d.prepared.choice.note + ")"; });

  m.def(
      "detect",
      [](py::object rgb, py::object depth, py::object camera, py::object dataset, py::object model,
         const std::string& method, double threshold, int candidates, int keep, py::object gripper, bool all_detections,
         bool depth_ranking, py::object depth_weights, double scale, double px_per_m, py::object pyramid,
         const std::string& id, py::object overlay, py::object overlay_dir, py::object intrinsics,
         double gripper_opening_mm, py::object out) {
        CheckDetectKeywords(method, threshold, candidates, keep, scale, px_per_m, gripper_opening_mm);
        pipeline::DetectRequest r =
            DetectRequestFrom(model, method, threshold, candidates, keep, gripper, all_detections, depth_ranking,
                              depth_weights, scale, px_per_m, pyramid, intrinsics, gripper_opening_mm);
        r.rgb = PathArg(rgb), r.depth = PathArg(depth), r.camera = PathArg(camera), r.dataset = PathArg(dataset);
        r.id = id, r.overlay = PathArg(overlay), r.overlay_dir = PathArg(overlay_dir);
        const std::string out_path = PathArg(out);
        const pipeline::ModelDetectors net = NetworkDetectors();
        return WithoutGilLogging([&](const Note& note) {
          pipeline::DetectResult d = pipeline::RunDetect(r, net, {note, DatasetLoader(note)});
          if (!out_path.empty()) SavePredictions(out_path, d.predictions);
          for (const auto& w : d.warnings) note("warning: " + w.ToString());
          return d.predictions;
        });
      },
      py::arg("rgb") = py::none(), py::arg("depth") = py::none(), py::arg("camera") = py::none(),
      py::arg("dataset") = py::none(), py::arg("model") = py::none(), py::arg("method") = "",
      py::arg("threshold") = 0.25, py::arg("candidates") = pipeline::FrameDetectOptions{}.detector_candidates,
      py::arg("keep") = pipeline::FrameDetectOptions{}.keep, py::arg("gripper") = py::none(),
      py::arg("all_detections") = false, py::arg("depth_ranking") = false, py::arg("depth_weights") = py::none(),
      py::arg("scale") = 0.0, py::arg("px_per_m") = 0.0, py::arg("pyramid") = py::none(), py::arg("id") = "",
      py::arg("overlay") = py::none(), py::arg("overlay_dir") = py::none(), py::arg("intrinsics") = py::none(),
      py::arg("gripper_opening_mm") = 0.0, py::arg("out") = py::none(),
      "`grasp detect` as a call: the same options by the same names (rgb + depth [+ camera], or dataset), the "
      "same result; written atomically to `out` when given. What the command says on stderr goes to the 'grasp' "
      "logger.");

  m.def(
      "iou", [](py::handle a, py::handle b) { return RectIoU(RectFrom(a, "a"), RectFrom(b, "b")); }, py::arg("a"),
      py::arg("b"), "The IoU of two rotated rectangles (Grasps or 4x2 corners).");
  m.def(
      "is_correct",
      [](py::handle pred, py::handle truth, double iou, double max_angle_deg) {
        MetricOptions o;
        o.iou_threshold = iou;
        o.max_angle_diff_rad = max_angle_deg * kPi / 180;
        return IsCorrectGrasp(RectFrom(pred, "pred"), TruthFrom(truth), o);
      },
      py::arg("pred"), py::arg("truth"), py::arg("iou") = 0.25, py::arg("max_angle_deg") = 30.0,
      "The Cornell rectangle metric: the angle within max_angle_deg (mod 180) of a labelled rectangle and the IoU "
      "with it above `iou` (strictly). truth: labelled rectangles (Grasps or 4x2 corners).");
  m.def(
      "best_iou",
      [](py::handle pred, py::handle truth, double max_angle_deg) {
        MetricOptions o;
        o.max_angle_diff_rad = max_angle_deg * kPi / 180;
        return BestMatchingIoU(RectFrom(pred, "pred"), TruthFrom(truth), o);
      },
      py::arg("pred"), py::arg("truth"), py::arg("max_angle_deg") = 30.0,
      "The best IoU over the labelled rectangles within the angle tolerance (0 when none is).");
}

}  // namespace grasp::python
