// grasp.Refiner (refine/refiner.h through pipeline/refine_request.h's one-frame part, options read once) and
// grasp.refine (`grasp refine` itself).
#include <chrono>

#include <pybind11/stl.h>

#include "python/src/bindings.h"
#include "python/src/convert.h"
#include <grasp/core/gripper_io.h>
#include <grasp/core/json_io.h>
#include <grasp/core/text.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/pipeline/refine_request.h>

namespace grasp::python {

namespace {

// A gripper keyword: None (the default kit), a grasp.Gripper, or a gripper file's path.
std::optional<GripperModel> GripperArg(py::handle h) {
  if (h.is_none()) return std::nullopt;
  if (py::isinstance<GripperModel>(h)) return h.cast<GripperModel>();
  return LoadGripper(PathArg(h));
}

void CheckMu(double mu) { CheckNumber(mu, NumberRange::Positive(10), "mu"); }

}  // namespace

void BindRefine(py::module_& m) {
  py::class_<refine::RefineCounts>(m, "RefineCounts")
      .def_readonly("grasps", &refine::RefineCounts::grasps)
      .def_readonly("force_closure", &refine::RefineCounts::force_closure)
      .def("__repr__", [](const refine::RefineCounts& c) {
        return "RefineCounts(grasps=" + std::to_string(c.grasps) +
               ", force_closure=" + std::to_string(c.force_closure) + ")";
      });

  py::class_<PyRefiner, std::shared_ptr<PyRefiner>>(
      m, "Refiner",
      "The refiner (Ceres against depth-edge and antipodal-contact residuals, NLopt's bounded global step; "
      "docs/refinement.md) with grasp refine's options: the gripper, the friction coefficient, the grasp set.")
      .def(py::init([](py::object gripper, double mu, bool grasp_set) {
             CheckMu(mu);
             auto r = std::make_shared<PyRefiner>();
             pipeline::RefineRequest req;
             req.mu = mu;
             req.no_grasp_set = !grasp_set;
             r->options = pipeline::RefineOptionsFor(req);
             if (auto g = GripperArg(gripper)) r->options.gripper = *g;
             return r;
           }),
           py::arg("gripper") = py::none(), py::arg("mu") = pipeline::RefineRequest{}.mu, py::arg("grasp_set") = true)
      .def_property_readonly("gripper", [](const PyRefiner& r) { return r.options.gripper; })
      .def_property_readonly("mu", [](const PyRefiner& r) { return r.options.friction_mu; })
      .def(
          "refine",
          [](const PyRefiner& r, py::handle depth, const CameraFile& camera, const ImagePredictions& image,
             std::optional<bool> approximate) {
            py::object keep;
            const cv::Mat z = DepthView(depth, "depth", &keep);
            CheckFrameSizes(nullptr, z, &camera);
            const bool approx = approximate.value_or(camera.source == IntrinsicsSource::kNominal);
            Predictions p;
            p.images.push_back(image);
            p.camera = camera;
            p.gripper = r.options.gripper;
            WithoutGil([&] {
              refine::RefineCounts counts;
              pipeline::RefineFrame(z, camera, approx, r.options, &p.images[0], &counts);
              return 0;
            });
            return p;
          },
          py::arg("depth"), py::arg("camera"), py::arg("image"), py::arg("approximate") = py::none(),
          "Refines one image's grasps against its depth (HxW float32 metres as the camera's depth kind measures "
          "them). Returns Predictions of that image, recording the gripper and the camera, as `grasp refine "
          "--camera` writes them (grasp.plan's input). approximate: geometry not to plan with (default: nominal "
          "intrinsics).");

  // The speed check's C++ side (scripts/bench_python.py): `runs` detect + refine calls on one frame in C++, the
  // same library calls as Detector.detect and Refiner.refine make, each run's wall time in seconds.
  m.def(
      "_bench_detect_refine",
      [](const PyDetector& d, const PyRefiner& r, py::handle bgr, py::handle depth, const CameraFile& camera,
         int runs) {
        py::object kb, kd;
        const cv::Mat b = ColourView(bgr, "bgr", &kb), z = DepthView(depth, "depth", &kd);
        CheckFrameSizes(&b, z, &camera);
        const pipeline::FrameCamera cam{camera.intrinsics, camera.depth_kind};
        const bool approx = camera.source == IntrinsicsSource::kNominal;
        return WithoutGil([&] {
          std::vector<double> secs;
          for (int i = 0; i < runs; ++i) {
            const auto t0 = std::chrono::steady_clock::now();
            ImagePredictions im = pipeline::DetectOneFrame(d.prepared, "frame", b, z, &cam);
            refine::RefineCounts counts;
            pipeline::RefineFrame(z, camera, approx, r.options, &im, &counts);
            secs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
          }
          return secs;
        });
      },
      py::arg("detector"), py::arg("refiner"), py::arg("bgr"), py::arg("depth"), py::arg("camera"),
      py::arg("runs") = 1);

  m.def(
      "refine",
      [](py::object predictions, py::object depth, py::object camera, py::object intrinsics,
         const std::string& depth_kind, py::object dataset, py::object rgb, py::object overlay, py::object overlay_dir,
         py::object gripper, double mu, bool no_grasp_set, py::object out) {
        CheckMu(mu);
        if (depth_kind != "z" && depth_kind != "range")
          throw InputError("depth_kind: z or range, got '" + depth_kind + "'");
        pipeline::RefineRequest r;
        r.depth = PathArg(depth), r.camera = PathArg(camera), r.intrinsics = PathArg(intrinsics);
        r.depth_kind = depth_kind, r.dataset = PathArg(dataset), r.rgb = PathArg(rgb);
        r.overlay = PathArg(overlay), r.overlay_dir = PathArg(overlay_dir), r.gripper = PathArg(gripper);
        r.mu = mu, r.no_grasp_set = no_grasp_set;
        std::optional<Predictions> given;
        if (py::isinstance<Predictions>(predictions)) {
          given = predictions.cast<Predictions>();
          r.in = "predictions";
        } else {
          r.in = PathArg(predictions);
        }
        const std::string out_path = PathArg(out);
        return WithoutGilLogging([&](const Note& note) {
          const pipeline::RequestHooks hooks{note, DatasetLoader(note)};
          pipeline::RefineResult x = given ? pipeline::RunRefineOn(*given, r, hooks) : pipeline::RunRefine(r, hooks);
          if (!out_path.empty()) SavePredictions(out_path, x.refined);
          return x.refined;
        });
      },
      py::arg("predictions"), py::arg("depth") = py::none(), py::arg("camera") = py::none(),
      py::arg("intrinsics") = py::none(), py::arg("depth_kind") = "z", py::arg("dataset") = py::none(),
      py::arg("rgb") = py::none(), py::arg("overlay") = py::none(), py::arg("overlay_dir") = py::none(),
      py::arg("gripper") = py::none(), py::arg("mu") = pipeline::RefineRequest{}.mu, py::arg("no_grasp_set") = false,
      py::arg("out") = py::none(),
      "`grasp refine` as a call: predictions (a file's path or grasp.Predictions) refined against one depth image "
      "(with camera, or intrinsics + depth_kind) or a dataset; the options by the command's names. Written "
      "atomically to `out` when given.");
}

}  // namespace grasp::python
