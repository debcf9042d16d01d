#include <grasp/pipeline/demo.h>

#include <sstream>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/detect/depth_blob_detector.h>
#include <grasp/detect/eval.h>
#include <grasp/detect/eval_io.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/pipeline/detect_request.h>
#include <grasp/pipeline/plan.h>
#include <grasp/pipeline/targets_io.h>
#include <grasp/refine/dataset_refine.h>
#include <grasp/sim/synth.h>

namespace grasp::pipeline {
namespace fs = std::filesystem;

void DemoOptions::Check() const {
  if (out.empty()) throw InputError("--out: empty");
  if (dataset.empty() && (count < 1 || count > 1000)) throw InputError("--count: must be in [1, 1000]");
  if (dataset.empty() && calibration.empty())
    throw InputError("--calibration: generated scenes need the camera's calibration over the arm");
}

DemoResult RunDemo(const DemoOptions& opt, const DemoHooks& hooks) {
  opt.Check();
  const auto step = [&](const std::string& s) {
    if (hooks.step) hooks.step(s);
  };
  const auto warn = [&](const std::string& s) {
    if (hooks.warning) hooks.warning(s);
  };
  const auto warn_list = [&](const std::vector<Warning>& list, size_t max_shown) {  // as the verbs print them
    for (size_t i = 0; i < list.size() && i < max_shown; ++i) warn("warning: " + list[i].ToString());
    if (list.size() > max_shown) warn("warning: ... and " + std::to_string(list.size() - max_shown) + " more");
  };
  const auto str = [](const auto&... parts) {
    std::ostringstream o;
    (o << ... << parts);
    return o.str();
  };
  const fs::path& out = opt.out;
  DemoResult result;
  const bool plan = !opt.calibration.empty();
  calibrate::HandEyeCalibration cal;
  sim::SynthOptions so;
  if (plan) {
    cal = calibrate::LoadCalibration(opt.calibration);
    so = SceneOptionsForCalibratedCamera(cal, opt.table_z_mm, opt.dataset.empty() && !opt.anywhere);
  }
  fs::path data = opt.dataset;
  if (data.empty()) {
    data = out / "scenes";
    const sim::SynthSummary s = sim::WriteSynthDataset(data, opt.count, opt.seed, so);
    step(str("[1/6] synth: ", s.scenes, " scenes seen by the calibrated camera over the arm's table, ", s.objects,
             " objects (", s.graspable_objects, " graspable by a ", so.gripper.max_opening_m * 1000, " mm gripper), ",
             s.positives, " labelled grasps -> ", data.string(), "\n"));
  } else {
    step("[1/6] dataset: " + data.string() + "\n");
  }
  const Dataset ds = LoadDataset(data);
  warn_list(ds.warnings, 5);
  Predictions p;
  if (opt.detect) {
    p = opt.detect(ds);
  } else {
    DepthBlobOptions dopt;
    if (opt.dataset.empty()) {  // our own scenes: the camera and the gripper are known
      dopt.focal_px = so.intrinsics.fx;
      dopt.gripper_max_opening_m = so.gripper.max_opening_m;
    }
    std::vector<Warning> warnings;
    FrameDetectOptions fo;
    fo.pyramid = {1};  // the baseline measures the depth in the frame's own pixels
    p = DetectDataset(DepthBlobFrameDetector(dopt), ds, fo, 0.25, false, &warnings);
    warn_list(warnings, 20);
  }
  result.predictions = out / "predictions.json";
  SavePredictions(result.predictions, p);
  result.images = static_cast<int>(p.images.size());
  step(str("[2/6] detect (", opt.detector, "): ", p.images.size(), " images -> ", result.predictions.string(), "\n"));

  Predictions refined = p;
  refine::RefineOptions ropt;
  const refine::DatasetRefineResult refinement = refine::RefineDatasetPredictions(ds, ropt, {}, &refined);
  if (!refinement.intrinsics.note.empty()) warn(refinement.intrinsics.note);
  for (const auto& w : refinement.warnings) warn("warning: " + w);
  RankForceClosureFirst(&refined);
  result.refined = out / "refined.json";
  SavePredictions(result.refined, refined);
  result.grasps_refined = refinement.counts.grasps;
  result.force_closure = refinement.counts.force_closure;
  step(str("[3/6] refine (Ceres + NLopt against the depth): ", refinement.counts.grasps, " grasps, ",
           refinement.counts.force_closure, " in force closure for the ", ropt.gripper.max_opening_m * 1000,
           " mm gripper -> ", result.refined.string(), "\n"));

  if (plan) {
    kinematics::PlanOptions popt = PlanOptionsFor(cal);
    popt.gripper = ropt.gripper;
    Targets t = PlanTargets(refined, cal, popt, true, result.refined.string());
    t.calibration = opt.calibration.string();
    t.refined = result.refined.string();
    result.targets = out / "targets.json";
    SaveTargets(result.targets, t);
    step(str("[4/6] plan (Dobot Magician joint targets through ", opt.calibration.string(),
             "): ", FormatPlanSummary(t, 6), "      -> ", result.targets.string(), "\n"));
    if (hooks.planned) hooks.planned(result.targets);
  } else {
    step("[4/6] plan: skipped (the dataset's camera is not the calibrated one; give --calibration for it)\n");
  }

  const EvalReport r = Evaluate(ds, p, EvalOptions{});
  const EvalReport rr = Evaluate(ds, refined, EvalOptions{});
  SaveEvalReport(out / "eval.json", r);
  SaveEvalReport(out / "eval_refined.json", rr);
  step("[5/6] eval (Cornell rectangle metric, top-1), detected:\n" + FormatEvalTable(r) + "      after refinement:\n" +
       FormatEvalTable(rr));
  int n = 0;
  for (const Sample& s : ds.samples) {
    std::vector<GraspRect> rects;
    if (const auto* ip = refined.Find(s.id))
      for (const auto& g : ip->grasps) rects.push_back(g.rect);
    WriteImageAtomic(out / "overlays" / (s.id + "_overlay.png"),
                     DrawOverlay(ReadColor(s.rgb_path), s.positives, rects));
    ++n;
  }
  step(str("[6/6] draw: ", n, " overlays of the refined grasps (ground truth blue, candidates black, best ",
           "green/red) -> ", (out / "overlays").string(), "\n"));
  return result;
}

void ChooseDemoDefaults(DemoOptions* d, const std::string& model, const fs::path& shipped_calibration,
                        const fs::path& shipped_model, const ModelDetectors& net) {
  if (d->calibration.empty() && d->dataset.empty()) d->calibration = shipped_calibration;
  const fs::path file = model.empty() ? shipped_model : fs::path(model);
  if (fs::exists(file) && (net.built || !model.empty())) {
    d->detect = [file, frame = net.frame](const Dataset& ds) {
      if (!frame) throw InputError("REM model " + file.string() + ": this program has no network to run it");
      // `grasp detect --dataset`'s chain and defaults (detect_frame.h)
      const FrameDetectOptions fo;
      double px_per_m = 0;
      std::string scale;
      const FrameDetector detect =
          frame(file.string(), fo.detector_threshold, &px_per_m, fo.detector_candidates, &scale);
      return DetectDataset(detect, ds, fo, 0.25);
    };
    d->detector = "REM model " + file.string();
  } else {
    d->detector = "depth-blob baseline: no model at " + file.string();
  }
}

}  // namespace grasp::pipeline
