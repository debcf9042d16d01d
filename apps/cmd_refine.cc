// grasp refine | bench refine | bench refine-dataset: option parsing and printing; the work is in
// pipeline/refine_request.h and bench/bench_refine.h.
#include <cstdlib>
#include <iostream>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/bench/bench_refine.h>
#include <grasp/bench/bench_refine_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/pipeline/refine_request.h>

namespace grasp::app {

void AddRefine(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts : pipeline::RefineRequest {
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "refine", "Refine grasp rectangles against the depth (Ceres + NLopt) and lift them to 3-D grasps in millimetres");
  sub->add_option("--rgb", o->rgb, "Colour image (for the overlay; with --depth)");
  sub->add_option("--depth", o->depth, "Depth image: .tiff float metres or .png 16-bit millimetres");
  sub->add_option("--depth-kind", o->depth_kind, "z (along the optical axis) or range (Euclidean)")
      ->check(CLI::IsMember({"z", "range"}));
  sub->add_option("--intrinsics", o->intrinsics, "Camera intrinsics JSON {fx, fy, cx, cy, width, height}");
  sub->add_option("--camera", o->camera,
                  "Camera file (docs/cameras.md) instead of --intrinsics/--depth-kind: intrinsics, depth units and "
                  "kind, calibrated or nominal (nominal: the grasps are flagged approximate)");
  sub->add_option("--dataset", o->dataset,
                  "Refine every image of a dataset instead (depth kind and intrinsics from it)");
  sub->add_option("--in", o->in, "Predictions to refine")->required();
  sub->add_option("--out", o->out, "Refined predictions (the input's format plus grasp3d)")->required();
  sub->add_option("--overlay", o->overlay, "Overlay PNG (single image)");
  sub->add_option("--overlay-dir", o->overlay_dir, "Folder of overlays (dataset)");
  sub->add_option("--gripper", o->gripper, "Gripper geometry JSON (default: the Dobot Magician gripper kit)");
  RealOption(sub->add_option("--mu", o->mu, "Friction coefficient of the friction-cone test"),
             NumberRange::Positive(10));
  sub->add_flag("--no-grasp-set", o->no_grasp_set,
                "Refine every candidate by the global step and the local solve, not from its object's grasp set "
                "(an ablation; docs/refinement.md)");
  cmds.push_back({sub, [o]() {
                    const pipeline::RefineResult r =
                        pipeline::RunRefine(*o, {[](const std::string& s) { std::cerr << s << "\n"; },
                                                 [](const std::filesystem::path& d) { return LoadDatasetVerbose(d); }});
                    SavePredictions(o->out, r.refined);
                    std::cout << "refined " << r.counts.grasps << " grasps (" << r.counts.force_closure
                              << " in force closure) -> " << o->out << "\n";
                    return 0;
                  }});
}

void AddBenchRefineDataset(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts {
    bench::BenchRefineDatasetOptions b;
    std::string dir, gripper, out, range_model = "table", overlay_background = "rgb";
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = bench.add_subcommand(
      "refine-dataset",
      "Refine a dataset's labelled positive rectangles: antipodal test before and after, movement, "
      "and how many still pass the rectangle metric against the labels");
  sub->add_option("--dataset", o->dir, "Dataset folder (Cornell layout)")->required();
  sub->add_option("--gripper", o->gripper, "Gripper geometry JSON");
  sub->add_option("--intrinsics", o->b.intrinsics,
                  "Camera intrinsics JSON (default: the dataset's, else nominal Kinect)");
  sub->add_option("--range-model", o->range_model,
                  "Without intrinsics, read range depth through the intrinsics that flatten the table (table) or "
                  "the nominal Kinect ones (nominal)")
      ->check(CLI::IsMember({"table", "nominal"}));
  sub->add_option("--overlay-dir", o->b.overlay_dir, "Write overlays of the first few images here");
  sub->add_option("--overlay-background", o->overlay_background,
                  "Draw overlays on the colour image (rgb) or on a colour map of the height above the table, "
                  "cropped around the labels (height)")
      ->check(CLI::IsMember({"rgb", "height"}));
  IntOption(sub->add_option("--overlays", o->b.overlays, "How many overlays"), NumberRange::Closed(0, 1000));
  sub->add_option("--out", o->out, "Also write the JSON here");
  cmds.push_back({sub, [o]() {
                    if (!o->gripper.empty()) o->b.gripper = LoadGripper(o->gripper);
                    o->b.range_model = refine::RangeModelFromString(o->range_model);
                    o->b.overlay_background = bench::OverlayBackgroundFromString(o->overlay_background);
                    const bench::BenchRefineDatasetResult r =
                        bench::BenchRefineDataset(LoadDatasetVerbose(o->dir), o->dir, o->b);
                    if (!r.intrinsics.note.empty()) std::cerr << r.intrinsics.note << "\n";
                    for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
                    Emit(bench::ToJson(r), o->out, 1);
                    return 0;
                  }});
}

void AddBenchRefine(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts : bench::BenchRefineOptions {
    bool json = false, no_centring = false, no_set = false;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = bench.add_subcommand(
      "refine", "Refiner against the Dex-Net 2.0 antipodal baseline on synthetic scenes with exact geometry");
  IntOption(sub->add_option("--scenes", o->scenes, "Number of synthetic scenes"), NumberRange::Closed(1, 2000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed of the scenes and of the perturbations"));
  sub->add_flag("--json", o->json, "Print JSON (the default prints it too)");
  sub->add_option("--out", o->out, "Also write the JSON here");
  sub->add_flag("--no-face-centring", o->no_centring,
                "Leave a grasp where the solver put it along its face (an ablation of the refiner's centring)");
  IntOption(sub->add_option("--restarts", o->restarts,
                            "Local solves started again from the global step's next-best points when one ends outside "
                            "force closure (0: an ablation)"),
            NumberRange::Closed(0, 100));
  sub->add_flag("--no-grasp-set", o->no_set,
                "Refine every candidate by the global step and the local solve, not from its object's grasp set "
                "(an ablation)");
  cmds.push_back({sub, [o]() {
                    o->centre_along_face = !o->no_centring;
                    o->grasp_set = !o->no_set;
                    o->debug = std::getenv("GRASP_BENCH_DEBUG") != nullptr;
                    Emit(bench::ToJson(bench::BenchRefine(*o)), o->out, 1);
                    return 0;
                  }});
}

}  // namespace grasp::app
