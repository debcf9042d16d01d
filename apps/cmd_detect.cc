// grasp detect | demo: option parsing and printing; the work is in pipeline/detect_request.h and pipeline/demo.h (the
// REM network's detectors handed in from apps/app_util.h) and arm/sim_execute.h.
#include <chrono>
#include <iomanip>
#include <iostream>

#include "apps/app_util.h"
#include <grasp/arm/sim_execute.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/pipeline/demo.h>
#include <grasp/pipeline/detect_request.h>

namespace grasp::app {

void AddDetect(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : pipeline::DetectRequest {
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand("detect", "Propose grasp rectangles on an RGB-D image or a whole dataset");
  sub->add_option("--camera", o->camera,
                  "Camera file (docs/cameras.md) of --rgb/--depth: the depth's units from it, and the REM model "
                  "searches the frame resized to the pixel scale it was trained at");
  sub->add_option("--model", o->model,
                  "REM model file (grasp train's best.pt, or data/models/...): the whole frame is searched");
  RealOption(sub->add_option("--threshold", o->threshold,
                             "With --model: confidence from which a written grasp is marked a candidate"),
             NumberRange::Closed(0, 1));
  IntOption(sub->add_option("--candidates", o->candidates,
                            "Rectangles the detector is asked for (after NMS, whatever their score), for the ranking "
                            "on objects to choose from"),
            NumberRange::Closed(1, 1000));
  IntOption(sub->add_option("--keep", o->keep, "Detections written per frame, best first (0: all)"),
            NumberRange::Closed(0, 1000));
  sub->add_option("--gripper", o->gripper,
                  "Gripper JSON whose opening a detection must not exceed to span an object, with --camera "
                  "(default: the Dobot Magician's; without a camera file the frame's scale is unknown: no limit)");
  sub->add_flag("--all-detections", o->all_detections,
                "The detector's ranking as it stands (default: only the detections on objects found on the "
                "table from depth, those whose closing line spans the object first)");
  sub->add_flag("--depth-ranking", o->depth_ranking,
                "With a camera: rank the detections on objects with the depth before the spanning rule (the "
                "detector's confidence less penalties for a loose, off-centre or wide closing line across the "
                "object), each written with its \"depth_rank\" (docs/detection.md: measured no better than the "
                "detector's order yet)");
  sub->add_option("--depth-weights", o->depth_weights,
                  "The depth ranking's three weights, loose,off-centre,wide (comma-separated; implies "
                  "--depth-ranking; default 0.5,0.5,0.5)");
  RealOption(sub->add_option("--scale", o->scale,
                             "Resize the frame by this factor before searching it (overrides the camera's choice and "
                             "the pyramid; excludes --px-per-m)"),
             NumberRange::Closed(0.1, 10));
  RealOption(sub->add_option("--px-per-m", o->px_per_m,
                             "The frame's pixels per metre at the table: resize it to the model's training scale "
                             "(overrides the camera's choice and the pyramid; excludes --scale)"),
             NumberRange::Closed(1, 1e6));
  sub->add_option("--pyramid", o->pyramid,
                  "Without a camera: the factors the frame is searched at, comma-separated (one: that factor; "
                  "several: every level searched, the detections joined, the most confident first, less 0.05 per "
                  "octave from 1; default 0.5,0.71,1,1.41)");
  sub->add_option("--method", o->method,
                  "rem (the shipped REM model, the default when its file is there) or depth-blob (the learning-free "
                  "baseline from depth)")
      ->check(CLI::IsMember({"rem", "depth-blob"}));
  sub->add_option("--rgb", o->rgb, "Colour image (with --depth)");
  sub->add_option("--depth", o->depth, "Depth image: .tiff float metres or .png 16-bit millimetres");
  sub->add_option("--id", o->id, "Image id in the output (default: from the colour file's name)");
  sub->add_option("--dataset", o->dataset, "Detect on every sample of a dataset instead");
  sub->add_option("--out", o->out, "Predictions file to write")->required();
  sub->add_option("--overlay", o->overlay, "Overlay PNG (single image)");
  sub->add_option("--overlay-dir", o->overlay_dir, "Folder for overlays (dataset)");
  sub->add_option("--intrinsics", o->intrinsics, "Camera intrinsics JSON (with --gripper-opening-mm)");
  RealOption(sub->add_option("--gripper-opening-mm", o->opening_mm, "Rank objects wider than the gripper last"),
             NumberRange::NonNegative(500));
  cmds.push_back({sub, [o]() {
                    o->shipped_model = ShippedDataDir() / "models" / "rem" / "model.pt";
                    const pipeline::DetectResult r =
                        pipeline::RunDetect(*o, NetworkDetectors(),
                                            {[](const std::string& s) { std::cerr << s << "\n"; },
                                             [](const std::filesystem::path& d) { return LoadDatasetVerbose(d); }});
                    PrintWarnings(r.warnings);
                    SavePredictions(o->out, r.predictions);
                    size_t n = 0;
                    for (const auto& im : r.predictions.images) n += im.grasps.size();
                    std::cout << "wrote " << n << " grasps for " << r.predictions.images.size() << " images to "
                              << o->out << "\n";
                    if (const long kb = PeakResidentKb(); kb > 0)
                      std::cout << "peak resident memory " << kb / 1024 << " MB\n";
                    return 0;
                  }});
}

void AddDemo(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : pipeline::DemoOptions {
    std::string model;
    bool execute_sim = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "demo", "The main job: generate RGB-D scenes, detect grasps, score them and draw overlays (no arguments needed)");
  sub->add_option("--out", o->out, "Output folder");
  sub->add_option("--dataset", o->dataset, "Run on this dataset instead of freshly generated scenes");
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
                    const auto t0 = std::chrono::steady_clock::now();
                    std::cout << "grasp demo -> " << std::filesystem::absolute(o->out).string() << "\n";
                    pipeline::ChooseDemoDefaults(o.get(), o->model,
                                                 ShippedDataDir() / "calibration" / "dobot_eye_to_hand.json",
                                                 ShippedDataDir() / "models" / "rem" / "model.pt", NetworkDetectors());
                    pipeline::DemoHooks hooks;
                    hooks.step = [](const std::string& s) { std::cout << s; };
                    hooks.warning = [](const std::string& s) { std::cerr << s << "\n"; };
                    if (o->execute_sim)
                      hooks.planned = [out = o->out](const std::filesystem::path& t) {
                        const auto r = arm::ExecuteFirstGraspSimulated(
                            t, out, [](const std::string& s) { std::cout << s << "\n"; });
                        // The poses were printed fixed, 3 decimals last: so is the time below, as it always was.
                        if (r && !r->reached.empty()) std::cout << std::fixed << std::setprecision(3);
                      };
                    pipeline::RunDemo(*o, hooks);
                    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
                    std::cout << "done in " << secs << " s\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
