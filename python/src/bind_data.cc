// grasp.Dataset and grasp.Sample (the dataset readers, `grasp dataset`), grasp.make_split (`grasp split`),
// grasp.evaluate (`grasp eval`), grasp.synth (`grasp synth`) and grasp.synth_scene (one of its scenes in memory).
#include <pybind11/stl.h>

#include "python/src/bindings.h"
#include "python/src/convert.h"
#include <grasp/detect/dataset.h>
#include <grasp/detect/eval.h>
#include <grasp/detect/eval_io.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/detect/split.h>
#include <grasp/detect/split_io.h>
#include <grasp/pipeline/dataset_report.h>
#include <grasp/pipeline/dataset_report_io.h>
#include <grasp/pipeline/detect_frame.h>
#include <grasp/pipeline/plan.h>
#include <grasp/sim/synth.h>

namespace grasp::python {

namespace {

py::array RectsArray(const std::vector<LabelledGrasp>& rects) {
  py::array_t<double> a({static_cast<py::ssize_t>(rects.size()), py::ssize_t{4}, py::ssize_t{2}});
  auto r = a.mutable_unchecked<3>();
  for (size_t i = 0; i < rects.size(); ++i)
    for (int k = 0; k < 4; ++k) r(i, k, 0) = rects[i].corners[k].x(), r(i, k, 1) = rects[i].corners[k].y();
  return a;
}

std::vector<std::string> WarningTexts(const std::vector<Warning>& ws) {
  std::vector<std::string> out;
  for (const auto& w : ws) out.push_back(w.ToString());
  return out;
}

// `grasp synth`'s options, by its names and defaults.
struct SynthArgs {
  sim::SynthOptions o;
  int first_id = 5000;
};
SynthArgs SynthOptionsFrom(int first_id, double gripper_opening_mm, std::optional<int> min_objects,
                           std::optional<int> max_objects, std::optional<double> tilt_deg,
                           const std::string& depth_format, py::object calibration, double table_z_mm) {
  SynthArgs a;
  // The ranges of grasp synth's options (apps/cmd_data.cc).
  CheckNumber(first_id, NumberRange::Closed(0, 9999), "first_id");
  CheckNumber(gripper_opening_mm, NumberRange::Positive(500), "gripper_opening_mm");
  if (min_objects) CheckNumber(*min_objects, NumberRange::Closed(1, 8), "min_objects");
  if (max_objects) CheckNumber(*max_objects, NumberRange::Closed(1, 8), "max_objects");
  if (tilt_deg) CheckNumber(*tilt_deg, NumberRange::Closed(0, 80), "tilt_deg");
  CheckNumber(table_z_mm, NumberRange::Any(1e4), "table_z_mm");
  if (depth_format != "tiff" && depth_format != "png") throw InputError("depth_format: tiff or png");
  if (min_objects) a.o.min_objects = *min_objects;
  if (max_objects) a.o.max_objects = *max_objects;
  if (tilt_deg) a.o.camera_tilt_max_deg = *tilt_deg;
  a.o.depth_format = depth_format;
  const std::string cal = PathArg(calibration);
  if (!cal.empty()) pipeline::SeeFromCalibration(cal, table_z_mm, &a.o);
  a.o.gripper.max_opening_m = gripper_opening_mm / 1000;
  a.o.Check();
  a.first_id = first_id;
  return a;
}

}  // namespace

void BindData(py::module_& m) {
  py::class_<Sample>(m, "Sample", "One labelled sample of a dataset: its files and its rectangles.")
      .def_readonly("id", &Sample::id)
      .def_readonly("object_id", &Sample::object_id, "-1 when unknown")
      .def_readonly("image_number", &Sample::image_number)
      .def_property_readonly("rgb_path", [](const Sample& s) { return s.rgb_path.string(); })
      .def_property_readonly("depth_path", [](const Sample& s) { return s.depth_path.string(); })
      .def_property_readonly(
          "positives", [](const Sample& s) { return RectsArray(s.positives); },
          "Nx4x2 corners of the positive rectangles (Cornell's order)")
      .def_property_readonly("negatives", [](const Sample& s) { return RectsArray(s.negatives); })
      .def(
          "read",
          [](const Sample& s) {
            std::pair<cv::Mat, cv::Mat> f =
                WithoutGil([&] { return std::make_pair(ReadColor(s.rgb_path), LoadSampleDepth(s)); });
            return py::make_tuple(ToArray(f.first), ToArray(f.second));
          },
          "(bgr, depth): the colour image and the depth in metres, as the detector reads them.")
      .def("__repr__", [](const Sample& s) {
        return "Sample(id='" + s.id + "', object_id=" + std::to_string(s.object_id) + ", " +
               std::to_string(s.positives.size()) + " positives)";
      });

  py::class_<Dataset>(m, "Dataset",
                      "A labelled dataset (Cornell's layout, synthetic scenes, the Cornell supplement, Jacquard), "
                      "as `grasp dataset` reads it.")
      .def_readonly("format", &Dataset::format)
      .def_property_readonly("root", [](const Dataset& d) { return d.root.string(); })
      .def_property_readonly("depth_kind", [](const Dataset& d) { return ToString(d.depth_kind); })
      .def_readonly("samples", &Dataset::samples, "The complete samples, sorted by id")
      .def_property_readonly("warnings", [](const Dataset& d) { return WarningTexts(d.warnings); })
      .def_property_readonly(
          "camera",
          [](const Dataset& d) -> py::object {
            const auto g = pipeline::DatasetGeometry(d);
            if (!g) return py::none();
            CameraFile c = CameraFile::Of(g->K);
            c.depth_kind = g->kind;
            return py::cast(c);
          },
          "The dataset's camera (its intrinsics.json), or None")
      .def(
          "find",
          [](const Dataset& d, const std::string& id) -> py::object {
            const Sample* s = d.Find(id);
            return s ? py::cast(*s) : py::none();
          },
          py::arg("id"))
      .def("__len__", [](const Dataset& d) { return d.samples.size(); })
      .def("__getitem__", [](const Dataset& d, py::ssize_t i) { return Item(d.samples, i, "sample"); })
      .def(
          "report",
          [](const Dataset& d, bool check_images) {
            const pipeline::DatasetReport r = WithoutGil([&] { return pipeline::ReportDataset(d, check_images); });
            return ToPython(pipeline::ToJson(d, r));
          },
          py::arg("check_images") = false, "The per-sample counts, as `grasp dataset --json` writes them.")
      .def("__repr__", [](const Dataset& d) {
        return "Dataset(" + d.format + ", " + std::to_string(d.samples.size()) + " samples, '" + d.root.string() + "')";
      });
  m.def(
      "load_dataset",
      [](py::object path, std::optional<std::string> kind) {
        const std::string p = PathArg(path);
        return WithoutGil([&] { return kind ? LoadDatasetOfKind(p, DatasetKindFromString(*kind)) : LoadDataset(p); });
      },
      py::arg("path"), py::arg("kind") = py::none(),
      "Reads a dataset folder (its kind recognised, or given); bad label rows are skipped and listed in "
      "`warnings`.");

  m.def(
      "make_split",
      [](const Dataset& ds, const std::string& split, int folds, uint64_t seed, double val_fraction) {
        CheckNumber(folds, NumberRange::Closed(2, 1000), "folds");
        CheckNumber(val_fraction, {0, 1, false, true}, "val_fraction");
        SplitOptions o;
        o.kind = SplitKindFromString(split);
        o.k = folds;
        o.seed = seed;
        o.val_fraction = val_fraction;
        o.Check();
        return ToPython(ToJson(MakeSplit(ds, o)));
      },
      py::arg("dataset"), py::arg("split") = "image", py::arg("folds") = SplitOptions{}.k,
      py::arg("seed") = SplitOptions{}.seed, py::arg("val_fraction") = SplitOptions{}.val_fraction,
      "A k-fold split, image- or object-wise (no object in two folds), as `grasp split` writes it (a dict).");

  py::class_<EvalReport>(m, "EvalReport", "Top-1 accuracy under the Cornell rectangle metric, per fold.")
      .def_readonly("thresholds", &EvalReport::thresholds)
      .def_readonly("mean", &EvalReport::mean, "Per threshold, over the folds")
      .def_readonly("std", &EvalReport::std, "Sample standard deviation over the folds (None: one fold)")
      .def_property_readonly("warnings", [](const EvalReport& r) { return WarningTexts(r.warnings); })
      .def_property_readonly(
          "table", [](const EvalReport& r) { return FormatEvalTable(r); }, "What `grasp eval` prints")
      .def(
          "to_dict", [](const EvalReport& r) { return ToPython(ToJson(r)); }, "As `grasp eval --json` writes it.")
      .def("__repr__", [](const EvalReport& r) {
        std::string s = "EvalReport(";
        for (size_t i = 0; i < r.thresholds.size() && i < r.mean.size(); ++i)
          s += (i ? ", " : "") + std::string("IoU ") + std::to_string(r.thresholds[i]).substr(0, 4) + ": " +
               std::to_string(100 * r.mean[i]).substr(0, 5) + "%";
        return s + ")";
      });
  m.def(
      "evaluate",
      [](const Dataset& ds, py::object predictions, const std::string& split, int folds, uint64_t seed,
         double val_fraction, py::object split_file, int fold, const std::vector<double>& thresholds) {
        EvalFilesOptions o;
        o.split_kind = split, o.folds = folds, o.seed = seed, o.val_fraction = val_fraction;
        o.split_file = PathArg(split_file), o.fold = fold, o.thresholds = thresholds;
        // The ranges of grasp eval's options (apps/cmd_eval.cc).
        for (double t : thresholds) CheckNumber(t, {0, 1, true, false}, "thresholds");
        if (thresholds.empty()) throw InputError("thresholds: at least one");
        if (!split.empty() && split != "image" && split != "object") throw InputError("split: image or object");
        CheckNumber(folds, NumberRange::Closed(2, 1000), "folds");
        CheckNumber(val_fraction, {0, 1, false, true}, "val_fraction");
        CheckNumber(fold, NumberRange::Closed(-1, 1000), "fold (-1: every fold)");
        if (py::isinstance<Predictions>(predictions)) {
          const Predictions p = predictions.cast<Predictions>();
          return WithoutGil([&] { return EvaluatePredictions(ds, p, o); });
        }
        o.predictions = PathArg(predictions);
        return WithoutGil([&] { return EvaluateFiles(ds, o); });
      },
      py::arg("dataset"), py::arg("predictions"), py::arg("split") = "", py::arg("folds") = EvalFilesOptions{}.folds,
      py::arg("seed") = EvalFilesOptions{}.seed, py::arg("val_fraction") = EvalFilesOptions{}.val_fraction,
      py::arg("split_file") = py::none(), py::arg("fold") = -1, py::arg("thresholds") = EvalFilesOptions{}.thresholds,
      "`grasp eval` as a call: top-1 predictions (a path or grasp.Predictions) scored with the Cornell rectangle "
      "metric on every image, on a split made here (split='image'|'object'), or on a split file's test folds.");

  m.def(
      "synth",
      [](py::object out, int count, uint64_t seed, int first_id, double gripper_opening_mm,
         std::optional<int> min_objects, std::optional<int> max_objects, std::optional<double> tilt_deg,
         const std::string& depth_format, py::object calibration, double table_z_mm) {
        CheckNumber(count, NumberRange::Closed(1, 4965), "count");
        const SynthArgs a = SynthOptionsFrom(first_id, gripper_opening_mm, min_objects, max_objects, tilt_deg,
                                             depth_format, calibration, table_z_mm);
        const std::string dir = PathArg(out);
        const sim::SynthSummary s =
            WithoutGil([&] { return sim::WriteSynthDataset(dir, count, seed, a.o, a.first_id); });
        py::dict d;
        d["scenes"] = s.scenes, d["objects"] = s.objects, d["graspable_objects"] = s.graspable_objects;
        d["positives"] = s.positives, d["negatives"] = s.negatives, d["description"] = s.Describe();
        return d;
      },
      py::arg("out"), py::arg("count") = 10, py::arg("seed") = 0, py::arg("first_id") = 5000,
      py::arg("gripper_opening_mm") = 27.5, py::arg("min_objects") = py::none(), py::arg("max_objects") = py::none(),
      py::arg("tilt_deg") = py::none(), py::arg("depth_format") = "tiff", py::arg("calibration") = py::none(),
      py::arg("table_z_mm") = -50.0,
      "`grasp synth` as a call: synthetic tabletop RGB-D scenes with exact grasp labels written in Cornell's "
      "layout (the same files); returns the counts.");

  py::class_<sim::SynthSample>(m, "SynthScene", "One synthetic scene in memory: its images, camera and labels.")
      .def_property_readonly("id", [](const sim::SynthSample& s) { return s.scene.id; })
      .def_property_readonly("bgr", [](const sim::SynthSample& s) { return ToArray(s.rendered.bgr, false); })
      .def_property_readonly(
          "depth", [](const sim::SynthSample& s) { return ToArray(s.rendered.depth_m, false); },
          "float32 z-depth in metres with the sensor's noise and holes (what is written)")
      .def_property_readonly("depth_true",
                             [](const sim::SynthSample& s) { return ToArray(s.rendered.depth_true_m, false); })
      .def_property_readonly(
          "object_index", [](const sim::SynthSample& s) { return ToArray(s.rendered.object_index, false); },
          "int32: -1 table, else the object's index")
      .def_property_readonly("camera", [](const sim::SynthSample& s) { return CameraFile::Of(s.scene.intrinsics); })
      .def_property_readonly("positives", [](const sim::SynthSample& s) { return RectsArray(s.positives); })
      .def_property_readonly("negatives", [](const sim::SynthSample& s) { return RectsArray(s.negatives); })
      .def("__repr__", [](const sim::SynthSample& s) {
        return "SynthScene(id='" + s.scene.id + "', " + std::to_string(s.scene.objects.size()) + " objects)";
      });
  m.def(
      "synth_scene",
      [](int index, uint64_t seed, int first_id, double gripper_opening_mm, std::optional<int> min_objects,
         std::optional<int> max_objects, std::optional<double> tilt_deg, py::object calibration, double table_z_mm) {
        if (index < 0) throw InputError("index: must be zero or positive");
        const SynthArgs a = SynthOptionsFrom(first_id, gripper_opening_mm, min_objects, max_objects, tilt_deg, "tiff",
                                             calibration, table_z_mm);
        return WithoutGil([&] { return sim::MakeSynthSample(index, seed, a.o, a.first_id); });
      },
      py::arg("index") = 0, py::arg("seed") = 0, py::arg("first_id") = 5000, py::arg("gripper_opening_mm") = 27.5,
      py::arg("min_objects") = py::none(), py::arg("max_objects") = py::none(), py::arg("tilt_deg") = py::none(),
      py::arg("calibration") = py::none(), py::arg("table_z_mm") = -50.0,
      "Scene `index` of what grasp.synth(seed=seed, first_id=first_id) writes, in memory.");
}

}  // namespace grasp::python
