// grasp detect | demo
#include <algorithm>
#include <chrono>
#include <atomic>
#include <iomanip>
#include <iostream>
#include <thread>
#include <regex>

#include <nlohmann/json.hpp>

#include "apps/app_util.h"
#include <grasp/core/camera_file.h>
#include <grasp/pipeline/scaled_detection.h>
#include <grasp/arm/execute.h>
#include <grasp/arm/sim_arm.h>
#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/grasp_to_joints.h>
#include <grasp/detect/depth_blob_detector.h>
#include <grasp/detect/eval.h>
#include <grasp/core/image_io.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions.h>
#include <grasp/sim/synth.h>
#include <grasp/pipeline/plan.h>
#include <grasp/refine/dataset_refine.h>
#include <grasp/refine/refiner.h>

namespace grasp::app {

namespace {

std::string IdFromRgbPath(const std::filesystem::path& rgb) {
  const std::string stem = rgb.stem().string();
  static const std::regex kCornell(R"((pcd\d{4})r)");
  std::smatch m;
  if (std::regex_match(stem, m, kCornell)) return m[1].str();
  return stem;
}

ImagePredictions DetectOne(const std::string& id, const cv::Mat& depth, const DepthBlobOptions& opt) {
  ImagePredictions ip;
  ip.id = id;
  const DepthBlobResult r = DetectDepthBlobs(depth, opt);
  for (const auto& g : r.grasps) {
    PredictedGrasp pg;
    pg.rect = g;
    ip.grasps.push_back(pg);
  }
  return ip;
}

// Detects on every sample of a dataset; samples whose depth cannot be read are reported and get an empty list.
Predictions DetectDataset(const Dataset& ds, const DepthBlobOptions& opt, std::vector<Warning>* warnings) {
  Predictions p;
  for (const Sample& s : ds.samples) {
    try {
      p.images.push_back(DetectOne(s.id, LoadSampleDepth(s), opt));
    } catch (const InputError& e) {
      warnings->push_back({"", 0, std::string(e.what()) + " (no prediction for " + s.id + ")"});
      p.images.push_back({s.id, {}, nlohmann::json::object()});
    }
  }
  return p;
}

}  // namespace

void AddDetect(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string method, rgb, depth, dir, out, overlay, overlay_dir, id, intrinsics, model, camera;
    double opening_mm = 0, threshold = 0.25;
    bool all_detections = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("detect", "Propose grasp rectangles on an RGB-D image or a whole dataset");
  sub->add_option("--camera", o->camera,
                  "Camera file (docs/cameras.md) of --rgb/--depth: the depth's units from it, and the REM model "
                  "searches the frame resized to the pixel scale it was trained at");
  sub->add_option("--model", o->model,
                  "REM model file (grasp train's best.pt, or data/models/...): the whole frame is searched");
  RealOption(sub->add_option("--threshold", o->threshold, "With --model: confidence from which a grasp is a candidate"),
             NumberRange::Closed(0, 1));
  sub->add_flag("--all-detections", o->all_detections,
                "With --camera and --model: the detector's ranking as it stands (default: only the detections on "
                "objects found on the table from depth, those whose closing line spans the object first)");
  sub->add_option("--method", o->method,
                  "rem (the shipped REM model, the default when its file is there) or depth-blob (the learning-free "
                  "baseline from depth)")
      ->check(CLI::IsMember({"rem", "depth-blob"}));
  sub->add_option("--rgb", o->rgb, "Colour image (with --depth)");
  sub->add_option("--depth", o->depth, "Depth image: .tiff float metres or .png 16-bit millimetres");
  sub->add_option("--id", o->id, "Image id in the output (default: from the colour file's name)");
  sub->add_option("--dataset", o->dir, "Detect on every sample of a dataset instead");
  sub->add_option("--out", o->out, "Predictions file to write")->required();
  sub->add_option("--overlay", o->overlay, "Overlay PNG (single image)");
  sub->add_option("--overlay-dir", o->overlay_dir, "Folder for overlays (dataset)");
  sub->add_option("--intrinsics", o->intrinsics, "Camera intrinsics JSON (with --gripper-opening-mm)");
  RealOption(sub->add_option("--gripper-opening-mm", o->opening_mm, "Rank objects wider than the gripper last"),
             NumberRange::NonNegative(500));
  cmds.push_back({sub, [o]() {
                    // Which detector: --model, else --method, else the shipped model when its file is there.
                    if (!o->model.empty() && o->method == "depth-blob")
                      throw InputError("--model and --method depth-blob exclude each other");
                    if (o->model.empty() && o->method != "depth-blob") {
                      const std::filesystem::path shipped = ShippedDataDir() / "models" / "rem" / "model.pt";
                      if ((NetworkBuilt() || o->method == "rem") && std::filesystem::exists(shipped)) {
                        o->model = shipped.string();
                        std::cerr << "detector: the shipped REM model " << o->model << " (no --model given)\n";
                      } else if (o->method == "rem") {
                        throw InputError("--method rem: no model file at " + shipped.string() +
                                         " (give --model, or --method depth-blob)");
                      } else {
                        std::cerr << "detector: the depth-blob baseline (no model file at " << shipped.string()
                                  << ")\n";
                      }
                    } else if (o->model.empty()) {
                      std::cerr << "detector: the depth-blob baseline (--method depth-blob)\n";
                    } else {
                      std::cerr << "detector: REM model " << o->model << "\n";
                    }
                    DepthBlobOptions opt;
                    if (o->opening_mm > 0) {
                      if (o->intrinsics.empty()) throw InputError("--gripper-opening-mm needs --intrinsics");
                      opt.focal_px = LoadIntrinsics(o->intrinsics).fx;
                      opt.gripper_max_opening_m = o->opening_mm / 1000;
                    }
                    Predictions p;
                    std::vector<Warning> warnings;
                    if (!o->dir.empty()) {
                      if (!o->rgb.empty() || !o->depth.empty())
                        throw InputError("give either --dataset or --rgb with --depth, not both");
                      Dataset ds = LoadDatasetVerbose(o->dir);
                      p = o->model.empty() ? DetectDataset(ds, opt, &warnings)
                                           : DetectDatasetWithModel(o->model, ds, o->threshold);
                      if (!o->overlay_dir.empty())
                        for (const Sample& s : ds.samples) {
                          std::vector<GraspRect> rects;
                          for (const auto& g : p.Find(s.id)->grasps) rects.push_back(g.rect);
                          WriteImageAtomic(std::filesystem::path(o->overlay_dir) / (s.id + "_overlay.png"),
                                           DrawOverlay(ReadColor(s.rgb_path), {}, rects));
                        }
                    } else {
                      if (o->rgb.empty() || o->depth.empty())
                        throw InputError("--rgb and --depth are both required (or give --dataset)");
                      std::optional<CameraFile> camera;
                      if (!o->camera.empty()) camera = LoadCameraFile(o->camera);
                      cv::Mat rgb = ReadColor(o->rgb);
                      cv::Mat depth;
                      if (camera) {
                        const DepthFrame f = ReadDepthFrame(o->depth, &*camera);
                        std::cerr << "depth: " << f.Describe() << "\n";
                        depth = f.depth_m;
                        rgb = Undistort(rgb, *camera, false);
                      } else {
                        depth = ReadDepth(o->depth);
                      }
                      if (rgb.size() != depth.size())
                        throw InputError(o->depth + ": depth size differs from " + o->rgb + "'s");
                      const std::string id = o->id.empty() ? IdFromRgbPath(o->rgb) : o->id;
                      if (camera && !o->model.empty()) {
                        double px_per_m = 0;
                        std::string model_scale;
                        // On objects: up to 100 rectangles for the filter to choose from (bench real's ranking with --threshold 0).
                        const auto detect = FrameDetectorWithModel(o->model, o->threshold, &px_per_m,
                                                                   o->all_detections ? 20 : 100, &model_scale);
                        // The table plane, fitted once on the z depth, gives the scale and the objects.
                        std::optional<refine::TablePlaneResult> table;
                        std::string no_table;
                        try {
                          table = refine::FitTablePlane(
                              refine::ToZDepth(depth, camera->depth_kind, camera->intrinsics), camera->intrinsics);
                        } catch (const InputError& e) {
                          no_table = e.what();
                        }
                        const pipeline::DetectionScale scale = pipeline::ScaleForFrame(
                            depth, camera->intrinsics, px_per_m, table ? &*table : nullptr);
                        std::cerr << "scale: " << scale.how << " (model " << model_scale << ")\n";
                        std::vector<GraspRect> ranked = pipeline::DetectAtScale(detect, rgb, depth, scale.factor);
                        if (!o->all_detections) {
                          try {
                            if (!table) throw InputError(no_table);
                            const refine::TabletopSegmentation seg = pipeline::SegmentFrame(
                                depth, camera->depth_kind, camera->intrinsics, {}, &*table);
                            const std::vector<GraspRect> on = pipeline::OnObjects(ranked, seg);
                            std::cerr << "objects: " << seg.Summary() << "; " << on.size() << " of " << ranked.size()
                                      << " detections on them"
                                      << (on.empty() ? ": the detector's ranking kept" : ", those spanning one first")
                                      << "\n";
                            if (!on.empty()) ranked = on;
                          } catch (const InputError& e) {
                            std::cerr << "objects: none found (" << e.what() << "): the detector's ranking kept\n";
                          }
                        }
                        ImagePredictions ip;
                        ip.id = id;
                        for (const GraspRect& r : ranked) {
                          PredictedGrasp g;
                          g.rect = r;
                          g.extra["candidate"] = r.score >= o->threshold;
                          ip.grasps.push_back(g);
                        }
                        p.images.push_back(ip);
                      } else {
                        p.images.push_back(o->model.empty() ? DetectOne(id, depth, opt)
                                                            : DetectImageWithModel(o->model, id, rgb, depth, o->threshold));
                      }
                      if (!o->overlay.empty()) {
                        std::vector<GraspRect> rects;
                        for (const auto& g : p.images[0].grasps) rects.push_back(g.rect);
                        WriteImageAtomic(o->overlay, DrawOverlay(rgb, {}, rects));
                      }
                    }
                    PrintWarnings(warnings);
                    SavePredictions(o->out, p);
                    size_t n = 0;
                    for (const auto& im : p.images) n += im.grasps.size();
                    std::cout << "wrote " << n << " grasps for " << p.images.size() << " images to " << o->out << "\n";
                    if (const long kb = PeakResidentKb(); kb > 0)
                      std::cout << "peak resident memory " << kb / 1024 << " MB\n";
                    return 0;
                  }});
}

namespace {

// grasp demo --execute-sim: the first planned grasp executed on a simulated arm served on a pseudo-terminal in this
// process (time x10), through the same driver and checks as grasp execute.
void ExecuteOnSimulatedArm(const std::string& targets_path, const std::filesystem::path& out) {
  const arm::TargetsFile t = arm::LoadTargets(targets_path);
  arm::PlannedGrasp g;
  try {
    g = arm::SelectGrasp(t, std::nullopt);
  } catch (const InputError& e) {
    std::cout << "      execute-sim: nothing to execute (" << e.what() << ")\n";
    return;
  }
  const std::vector<std::string> problems = arm::CheckWaypoints(g, t);
  if (!problems.empty()) throw InputError("execute-sim: " + problems.front());
  arm::SimArmOptions so;
  so.time_scale = 10;
  const arm::ExecuteResult r =
      arm::ExecuteOnSimulatedArm(g, (out / "sim_arm.pty").string(), (out / "execute_sim.jsonl").string(), so);
  std::cout << "      execute-sim: grasp " << g.index << " of " << g.image_id << " on a simulated Dobot Magician\n";
  for (const arm::WaypointResult& w : r.reached)
    std::cout << "        " << w.name << ": reached (" << std::fixed << std::setprecision(2) << w.reported.x << ", "
              << w.reported.y << ", " << w.reported.z << ") mm, r " << w.reported.r << " deg, "
              << std::setprecision(3) << w.error_mm << " mm from the target\n";
  if (!r.ok) throw std::runtime_error("execute-sim: stopped at " + r.failed_step + ": " + r.cause);
  std::cout << "      execute-sim: done (log " << (out / "execute_sim.jsonl").string() << ")\n";
}

}  // namespace

void AddDemo(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string out = "grasp_demo";
    std::string dir, model;
    int count = 6;
    uint64_t seed = 0;
    std::string calibration;
    double table_z_mm = -50;
    bool anywhere = false, execute_sim = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "demo", "The main job: generate RGB-D scenes, detect grasps, score them and draw overlays (no arguments needed)");
  sub->add_option("--out", o->out, "Output folder");
  sub->add_option("--dataset", o->dir, "Run on this dataset instead of freshly generated scenes");
  sub->add_option("--model", o->model, "REM model file (default: the shipped data/models/rem/model.pt)");
  IntOption(sub->add_option("--count", o->count, "Scenes to generate"), NumberRange::Closed(1, 1000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed of the generated scenes"));
  sub->add_option("--calibration", o->calibration,
                  "Eye-to-hand calibration of the camera over the Dobot (default: the shipped example, "
                  "data/calibration/dobot_eye_to_hand.json); generated scenes are seen from its camera");
  RealOption(
      sub->add_option("--table-z-mm", o->table_z_mm, "Height of the generated scenes' table in the arm's base frame"),
      NumberRange::Any(1e4));
  sub->add_flag("--anywhere", o->anywhere,
                "Generated scenes: objects anywhere in view and of any size (default: where the arm reaches, "
                "170-290 mm from its base axis, and graspable by the gripper)");
  sub->add_flag("--execute-sim", o->execute_sim,
                "Execute the first planned grasp on a simulated Dobot Magician and print the poses reached");
  cmds.push_back({sub, [o]() {
                    namespace fs = std::filesystem;
                    const auto t0 = std::chrono::steady_clock::now();
                    const fs::path out = o->out;
                    fs::path data = o->dir;
                    std::cout << "grasp demo -> " << fs::absolute(out).string() << "\n";
                    // The camera over the arm: generated scenes are what it sees; a dataset from another camera is
                    // planned only with a calibration given for it.
                    const bool plan = o->dir.empty() || !o->calibration.empty();
                    const std::string cal_path = !o->calibration.empty()
                                                     ? o->calibration
                                                     : (ShippedDataDir() / "calibration" / "dobot_eye_to_hand.json").string();
                    calib::HandEyeCalibration cal;
                    sim::SynthOptions so;
                    if (plan) {
                      cal = calib::LoadCalibration(cal_path);
                      so = pipeline::SceneOptionsForCalibratedCamera(cal, o->table_z_mm, o->dir.empty() && !o->anywhere);
                    }
                    if (data.empty()) {
                      data = out / "scenes";
                      const sim::SynthSummary s = sim::WriteSynthDataset(data, o->count, o->seed, so);
                      std::cout << "[1/6] synth: " << s.scenes << " scenes seen by the calibrated camera over the arm's table, "
                                << s.objects << " objects (" << s.graspable_objects << " graspable by a "
                                << so.gripper.max_opening_m * 1000 << " mm gripper), " << s.positives
                                << " labelled grasps -> " << data.string() << "\n";
                    } else {
                      std::cout << "[1/6] dataset: " << data.string() << "\n";
                    }
                    Dataset ds = LoadDatasetVerbose(data, true);
                    PrintWarnings(ds.warnings, 5);
                    std::vector<Warning> warnings;
                    DepthBlobOptions dopt;
                    if (o->dir.empty()) {  // our own scenes: the camera and the gripper are known
                      dopt.focal_px = so.intrinsics.fx;
                      dopt.gripper_max_opening_m = so.gripper.max_opening_m;
                    }
                    // The shipped REM model when it is there (a source checkout always has it), else the baseline.
                    const fs::path model = o->model.empty() ? ShippedDataDir() / "models" / "rem" / "model.pt"
                                                            : fs::path(o->model);
                    const bool use_model = fs::exists(model) && (NetworkBuilt() || !o->model.empty());
                    const Predictions p = use_model ? DetectDatasetWithModel(model.string(), ds, 0.25)
                                                    : DetectDataset(ds, dopt, &warnings);
                    PrintWarnings(warnings);
                    SavePredictions(out / "predictions.json", p);
                    std::cout << "[2/6] detect ("
                              << (use_model ? "REM model " + model.string()
                                            : std::string("depth-blob baseline: no model at ") + model.string())
                              << "): " << p.images.size() << " images -> " << (out / "predictions.json").string()
                              << "\n";
                    Predictions refined = p;
                    refine::RefineOptions ropt;
                    const refine::DatasetRefineResult refinement = refine::RefineDatasetPredictions(ds, ropt, {}, &refined);
                    if (!refinement.intrinsics.note.empty()) std::cerr << refinement.intrinsics.note << "\n";
                    for (const auto& w : refinement.warnings) std::cerr << "warning: " << w << "\n";
                    pipeline::RankForceClosureFirst(&refined);
                    SavePredictions(out / "refined.json", refined);
                    std::cout << "[3/6] refine (Ceres + NLopt against the depth): " << refinement.counts.grasps << " grasps, "
                              << refinement.counts.force_closure << " in force closure for the " << ropt.gripper.max_opening_m * 1000
                              << " mm gripper -> " << (out / "refined.json").string() << "\n";
                    if (plan) {
                      calib::PlanOptions popt = pipeline::PlanOptionsFor(cal);
                      popt.gripper = ropt.gripper;
                      pipeline::Targets t =
                          pipeline::PlanTargets(refined, cal, popt, true, (out / "refined.json").string());
                      t.calibration = cal_path;
                      t.refined = (out / "refined.json").string();
                      pipeline::SaveTargets(out / "targets.json", t);
                      std::cout << "[4/6] plan (Dobot Magician joint targets through " << cal_path << "): "
                                << pipeline::FormatPlanSummary(t, 6) << "      -> " << (out / "targets.json").string() << "\n";
                      if (o->execute_sim) ExecuteOnSimulatedArm((out / "targets.json").string(), out);
                    } else {
                      std::cout << "[4/6] plan: skipped (the dataset's camera is not the calibrated one; give "
                                   "--calibration for it)\n";
                    }
                    const EvalReport r = Evaluate(ds, p, EvalOptions{});
                    const EvalReport rr = Evaluate(ds, refined, EvalOptions{});
                    WriteFileAtomic(out / "eval.json", ToJson(r).dump(1) + "\n");
                    WriteFileAtomic(out / "eval_refined.json", ToJson(rr).dump(1) + "\n");
                    std::cout << "[5/6] eval (Cornell rectangle metric, top-1), detected:\n" << FormatEvalTable(r)
                              << "      after refinement:\n" << FormatEvalTable(rr);
                    int n = 0;
                    for (const Sample& s : ds.samples) {
                      std::vector<GraspRect> rects;
                      if (const auto* ip = refined.Find(s.id))
                        for (const auto& g : ip->grasps) rects.push_back(g.rect);
                      WriteImageAtomic(out / "overlays" / (s.id + "_overlay.png"),
                                       DrawOverlay(ReadColor(s.rgb_path), s.positives, rects));
                      ++n;
                    }
                    std::cout << "[6/6] draw: " << n << " overlays of the refined grasps (ground truth blue, candidates black, best "
                              << "green/red) -> " << (out / "overlays").string() << "\n";
                    const double secs =
                        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                    std::cout << "done in " << secs << " s\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
