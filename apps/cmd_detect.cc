// grasp detect | demo
#include <chrono>
#include <iomanip>
#include <iostream>
#include <regex>

#include "apps/app_util.h"
#include <grasp/core/camera_file.h>
#include <grasp/core/camera_io.h>
#include <grasp/core/frame_folder.h>
#include <grasp/core/gripper_io.h>
#include <grasp/pipeline/demo.h>
#include <grasp/pipeline/detect_frame.h>
#include <grasp/arm/execute.h>
#include <grasp/arm/sim_arm.h>
#include <grasp/detect/depth_blob_detector.h>
#include <grasp/core/image_io.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>

namespace grasp::app {

namespace {

std::string IdFromRgbPath(const std::filesystem::path& rgb) {
  const std::string stem = rgb.stem().string();
  static const std::regex kCornell(R"((pcd\d{4})r)");
  std::smatch m;
  if (std::regex_match(stem, m, kCornell)) return m[1].str();
  return stem;
}

}  // namespace

void AddDetect(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string method, rgb, depth, dir, out, overlay, overlay_dir, id, intrinsics, model, camera, gripper;
    double opening_mm = 0, threshold = 0.25;
    int candidates = pipeline::FrameDetectOptions{}.detector_candidates, keep = pipeline::FrameDetectOptions{}.keep;
    bool all_detections = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("detect", "Propose grasp rectangles on an RGB-D image or a whole dataset");
  sub->add_option("--camera", o->camera,
                  "Camera file (docs/cameras.md) of --rgb/--depth: the depth's units from it, and the REM model "
                  "searches the frame resized to the pixel scale it was trained at");
  sub->add_option("--model", o->model,
                  "REM model file (grasp train's best.pt, or data/models/...): the whole frame is searched");
  RealOption(sub->add_option("--threshold", o->threshold,
                             "With --model: confidence from which a grasp is a candidate (without --camera also the "
                             "least a detection scores to be written, the best always)"),
             NumberRange::Closed(0, 1));
  IntOption(sub->add_option("--candidates", o->candidates,
                            "With --camera: rectangles the detector is asked for (after NMS, whatever their score), "
                            "for the ranking on objects to choose from"),
            NumberRange::Closed(1, 1000));
  IntOption(sub->add_option("--keep", o->keep, "With --camera: detections written, best first (0: all)"),
            NumberRange::Closed(0, 1000));
  sub->add_option("--gripper", o->gripper,
                  "With --camera: gripper JSON whose opening a detection must not exceed to span an object "
                  "(default: the Dobot Magician's)");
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
  cmds.push_back(
      {sub, [o]() {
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
             std::cerr << "detector: the depth-blob baseline (no model file at " << shipped.string() << ")\n";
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
           p = o->model.empty() ? DetectDatasetDepthBlobs(ds, opt, &warnings)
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
           const std::string id = o->id.empty() ? IdFromRgbPath(o->rgb) : o->id;
           cv::Mat rgb, depth;
           std::optional<Frame> frame;  // with --camera: undistorted, depth in its units
           if (!o->camera.empty()) {
             frame = LoadFrame({id, o->depth, o->rgb, {}, o->camera});
             std::cerr << "depth: " << frame->depth.Describe() << "\n";
             rgb = frame->bgr;
             depth = frame->depth.depth_m;
           } else {
             rgb = ReadColor(o->rgb);
             depth = ReadDepth(o->depth);
             if (rgb.size() != depth.size()) throw InputError(o->depth + ": depth size differs from " + o->rgb + "'s");
           }
           if (frame) {
             // The chain `grasp bench real` runs, with the same defaults (pipeline/detect_frame.h).
             pipeline::FrameDetectOptions fo;
             fo.find_objects = fo.objects_only = !o->all_detections;
             fo.detector_candidates = o->candidates, fo.keep = o->keep;
             if (!o->gripper.empty()) fo.max_opening_m = LoadGripper(o->gripper).max_opening_m;
             std::string model_scale = "none: the depth-blob baseline";
             const pipeline::FrameDetector detect =
                 o->model.empty() ? pipeline::DepthBlobFrameDetector(opt)
                                  : FrameDetectorWithModel(o->model, fo.detector_threshold, &fo.model_px_per_m,
                                                           fo.detector_candidates, &model_scale);
             const pipeline::FrameDetection d =
                 pipeline::DetectFrame(detect, rgb, depth, frame->camera.depth_kind, frame->camera.intrinsics, fo);
             std::cerr << "scale: " << d.scale.how << " (model " << model_scale << ")\n";
             if (d.objects)
               std::cerr << "objects: " << d.objects->Summary() << "; " << d.on_objects.size() << " of "
                         << d.detected.size() << " detections on them"
                         << (d.on_objects.empty() ? ": the detector's ranking kept" : ", those spanning one first")
                         << "\n";
             else if (fo.find_objects)
               std::cerr << "objects: none found (" << d.no_objects << "): the detector's ranking kept\n";
             p.images.push_back(RankedPredictions(id, d.ranked, o->threshold));
             if (o->model.empty())  // the baseline's scores are no confidences: no candidate flag
               for (PredictedGrasp& g : p.images.back().grasps) g.candidate.reset();
           } else {
             p.images.push_back(o->model.empty() ? DepthBlobPredictions(id, depth, opt)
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
         if (const long kb = PeakResidentKb(); kb > 0) std::cout << "peak resident memory " << kb / 1024 << " MB\n";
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
              << w.reported.y << ", " << w.reported.z << ") mm, r " << w.reported.r << " deg, " << std::setprecision(3)
              << w.error_mm << " mm from the target\n";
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
                    std::cout << "grasp demo -> " << fs::absolute(o->out).string() << "\n";
                    pipeline::DemoOptions d;
                    d.out = o->out, d.dataset = o->dir, d.count = o->count, d.seed = o->seed;
                    d.table_z_mm = o->table_z_mm, d.anywhere = o->anywhere;
                    // The camera over the arm: generated scenes are what it sees; a dataset from another camera is
                    // planned only with a calibration given for it.
                    if (!o->calibration.empty())
                      d.calibration = o->calibration;
                    else if (o->dir.empty())
                      d.calibration = ShippedDataDir() / "calibration" / "dobot_eye_to_hand.json";
                    // The shipped REM model when it is there (a source checkout always has it), else the baseline.
                    const fs::path model =
                        o->model.empty() ? ShippedDataDir() / "models" / "rem" / "model.pt" : fs::path(o->model);
                    if (fs::exists(model) && (NetworkBuilt() || !o->model.empty())) {
                      d.detect = [model](const Dataset& ds) {
                        return DetectDatasetWithModel(model.string(), ds, 0.25);
                      };
                      d.detector = "REM model " + model.string();
                    } else {
                      d.detector = "depth-blob baseline: no model at " + model.string();
                    }
                    pipeline::DemoHooks hooks;
                    hooks.step = [](const std::string& s) { std::cout << s; };
                    hooks.warning = [](const std::string& s) { std::cerr << s << "\n"; };
                    if (o->execute_sim)
                      hooks.planned = [out = d.out](const fs::path& t) { ExecuteOnSimulatedArm(t.string(), out); };
                    pipeline::RunDemo(d, hooks);
                    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                    std::cout << "done in " << secs << " s\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
