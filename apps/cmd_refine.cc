// grasp refine | bench refine | bench refine-dataset: option parsing and printing; the work is in refine/
// (refiner.h, dataset_refine.h) and bench/bench_refine.h.
#include <cstdlib>
#include <iostream>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/core/camera_file.h>
#include <grasp/core/camera_file_io.h>
#include <grasp/core/camera_io.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/image_io.h>
#include <grasp/detect/overlay.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/bench/bench_refine.h>
#include <grasp/bench/bench_refine_io.h>
#include <grasp/refine/dataset_refine.h>
#include <grasp/refine/refiner.h>

namespace grasp::app {

using refine::PreparedScene;
using refine::RefineOptions;

void PrintRefineNotes(const refine::DatasetRefineResult& r) {
  if (!r.intrinsics.note.empty()) std::cerr << r.intrinsics.note << "\n";
  for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
}

void AddRefine(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string rgb, depth, intrinsics, in, out, overlay, overlay_dir, dir, gripper, depth_kind = "z", camera;
    double mu = 0.5;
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
  sub->add_option("--dataset", o->dir, "Refine every image of a dataset instead (depth kind and intrinsics from it)");
  sub->add_option("--in", o->in, "Predictions to refine")->required();
  sub->add_option("--out", o->out, "Refined predictions (the input's format plus grasp3d)")->required();
  sub->add_option("--overlay", o->overlay, "Overlay PNG (single image)");
  sub->add_option("--overlay-dir", o->overlay_dir, "Folder of overlays (dataset)");
  sub->add_option("--gripper", o->gripper, "Gripper geometry JSON (default: the Dobot Magician gripper kit)");
  RealOption(sub->add_option("--mu", o->mu, "Friction coefficient of the friction-cone test"),
             NumberRange::Positive(10));
  cmds.push_back({sub, [o]() {
                    RefineOptions opt;
                    opt.friction_mu = o->mu;
                    if (!o->gripper.empty()) opt.gripper = LoadGripper(o->gripper);
                    Predictions p = LoadPredictions(o->in);
                    refine::RefineCounts counts;
                    if (!o->dir.empty()) {
                      Dataset ds = LoadDatasetVerbose(o->dir);
                      const refine::DatasetRefineResult r =
                          refine::RefineDatasetPredictions(ds, opt, {o->intrinsics, o->overlay_dir}, &p);
                      PrintRefineNotes(r);
                      counts = r.counts;
                    } else {
                      if (o->depth.empty() || (o->intrinsics.empty() && o->camera.empty()))
                        throw InputError("--depth and --camera (or --intrinsics) are required (or give --dataset)");
                      if (!o->intrinsics.empty() && !o->camera.empty())
                        throw InputError("give --camera or --intrinsics, not both");
                      if (p.images.size() != 1)
                        throw InputError(o->in + ": with --depth the predictions must hold exactly one image (found " +
                                         std::to_string(p.images.size()) + ")");
                      Intrinsics K;
                      cv::Mat depth;
                      DepthKind kind = DepthKindFromString(o->depth_kind);
                      bool approximate = kind == DepthKind::kRange;
                      if (!o->camera.empty()) {
                        const CameraFile camera = LoadCameraFile(o->camera);
                        const DepthFrame f = ReadDepthFrame(o->depth, &camera);
                        std::cerr << "depth: " << f.Describe() << "; intrinsics " << ToString(camera.source) << "\n";
                        K = camera.intrinsics;
                        depth = f.depth_m;
                        kind = camera.depth_kind;
                        approximate = camera.source == IntrinsicsSource::kNominal;
                        p.camera = camera;
                      } else {
                        K = LoadIntrinsics(o->intrinsics);
                        depth = ReadDepth(o->depth);
                        CameraFile camera;
                        camera.intrinsics = K;
                        camera.depth_kind = kind;
                        p.camera = camera;
                      }
                      p.gripper = opt.gripper;
                      const PreparedScene scene = refine::PrepareScene(depth, kind, K, opt, approximate);
                      const auto rects = refine::RefineImagePredictions(scene, &p.images[0], opt, &counts);
                      if (!o->overlay.empty()) {
                        if (o->rgb.empty()) throw InputError("--overlay needs --rgb");
                        WriteImageAtomic(o->overlay, DrawOverlay(ReadColor(o->rgb), {}, rects));
                      }
                    }
                    SavePredictions(o->out, p);
                    std::cout << "refined " << counts.grasps << " grasps (" << counts.force_closure
                              << " in force closure) -> " << o->out << "\n";
                    return 0;
                  }});
}

void AddBenchRefineDataset(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts {
    std::string dir, gripper, intrinsics, out, overlay_dir, range_model = "table", overlay_background = "rgb";
    int overlays = 4;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = bench.add_subcommand(
      "refine-dataset",
      "Refine a dataset's labelled positive rectangles: antipodal test before and after, movement, "
      "and how many still pass the rectangle metric against the labels");
  sub->add_option("--dataset", o->dir, "Dataset folder (Cornell layout)")->required();
  sub->add_option("--gripper", o->gripper, "Gripper geometry JSON");
  sub->add_option("--intrinsics", o->intrinsics,
                  "Camera intrinsics JSON (default: the dataset's, else nominal Kinect)");
  sub->add_option("--range-model", o->range_model,
                  "Without intrinsics, read range depth through the intrinsics that flatten the table (table) or "
                  "the nominal Kinect ones (nominal)")
      ->check(CLI::IsMember({"table", "nominal"}));
  sub->add_option("--overlay-dir", o->overlay_dir, "Write overlays of the first few images here");
  sub->add_option("--overlay-background", o->overlay_background,
                  "Draw overlays on the colour image (rgb) or on a colour map of the height above the table, "
                  "cropped around the labels (height)")
      ->check(CLI::IsMember({"rgb", "height"}));
  IntOption(sub->add_option("--overlays", o->overlays, "How many overlays"), NumberRange::Closed(0, 1000));
  sub->add_option("--out", o->out, "Also write the JSON here");
  cmds.push_back({sub, [o]() {
                    bench::BenchRefineDatasetOptions opt;
                    if (!o->gripper.empty()) opt.gripper = LoadGripper(o->gripper);
                    opt.intrinsics = o->intrinsics;
                    opt.range_model = refine::RangeModelFromString(o->range_model);
                    opt.overlay_dir = o->overlay_dir;
                    opt.overlay_background = bench::OverlayBackgroundFromString(o->overlay_background);
                    opt.overlays = o->overlays;
                    Dataset ds = LoadDatasetVerbose(o->dir);
                    const bench::BenchRefineDatasetResult r = bench::BenchRefineDataset(ds, o->dir, opt);
                    if (!r.intrinsics.note.empty()) std::cerr << r.intrinsics.note << "\n";
                    for (const auto& w : r.warnings) std::cerr << "warning: " << w << "\n";
                    const std::string text = bench::ToJson(r).dump(1);
                    std::cout << text << "\n";
                    if (!o->out.empty()) WriteFileAtomic(o->out, text + "\n");
                    return 0;
                  }});
}

void AddBenchRefine(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts {
    int scenes = 20;
    uint64_t seed = 0;
    bool json = false, no_centring = false;
    int restarts = 3;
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
  cmds.push_back({sub, [o]() {
                    bench::BenchRefineOptions opt;
                    opt.centre_along_face = !o->no_centring;
                    opt.restarts = o->restarts;
                    opt.scenes = o->scenes;
                    opt.seed = o->seed;
                    opt.debug = std::getenv("GRASP_BENCH_DEBUG") != nullptr;
                    const std::string text = bench::ToJson(bench::BenchRefine(opt)).dump(1);
                    std::cout << text << "\n";
                    if (!o->out.empty()) WriteFileAtomic(o->out, text + "\n");
                    return 0;
                  }});
}

}  // namespace grasp::app
