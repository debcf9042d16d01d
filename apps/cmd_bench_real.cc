// grasp bench real: detection and refinement on the real frames of calibrated cameras (bench/bench_real.h).
#include <algorithm>
#include <iostream>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/bench/bench_real_io.h>
#include <grasp/bench/bench_real_summary.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/image_io.h>
#include <grasp/core/text.h>
#include <grasp/pipeline/detect_request.h>

namespace grasp::app {

void AddBenchReal(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opt {
    bench::RealBenchOptions b;
    std::string dataset, method = "rem", model, gripper, out, nominal = "gqcnn_primesense", overlay_dir;
    // The detector's request: `grasp detect --camera`'s defaults (pipeline/detect_frame.h).
    int candidates = pipeline::FrameDetectOptions{}.detector_candidates, overlay_width = 0;
    double threshold = pipeline::FrameDetectOptions{}.detector_threshold;
    bool json = false, all_detections = false, depth_ranking = false, no_centring = false, overlay_jpeg = false,
         no_proposals = false, no_set = false;
  };
  auto o = std::make_shared<Opt>();
  CLI::App* sub = bench.add_subcommand(
      "real",
      "Detect and refine on real RGB-D frames with camera files (e.g. ../shared/data/rgbd_real): table fit, "
      "top-1 on a masked object, force closure, movement, stability, time per frame");
  sub->add_option("--dataset", o->dataset, "Folder of frames (grasp frames finds them)")->required();
  sub->add_option("--method", o->method, "rem (the shipped model or --model) or depth-blob")
      ->check(CLI::IsMember({"rem", "depth-blob"}));
  sub->add_option("--model", o->model, "REM model file (default: the shipped one)");
  sub->add_option("--gripper", o->gripper, "Gripper JSON (default: the Dobot Magician's)");
  IntOption(sub->add_option("--top-k", o->b.top_k, "Detections refined per frame"), NumberRange::Closed(1, 100));
  IntOption(sub->add_option("--trials", o->b.stability_trials, "Perturbations per frame for the stability measure"),
            NumberRange::Closed(0, 1000));
  RealOption(sub->add_option("--threshold", o->threshold, "Keep detections scoring at least this (the best always)"),
             NumberRange::Closed(0.0, 1.0));
  IntOption(sub->add_option("--candidates", o->candidates, "At most this many detections per frame (after NMS)"),
            NumberRange::Closed(1, 1000));
  sub->add_flag("--all-detections", o->all_detections,
                "Refine the detector's ranking as it stands, not only detections on objects found on the table");
  sub->add_flag("--depth-ranking", o->depth_ranking,
                "Rank the detections on objects with the depth first (grasp detect's --depth-ranking)");
  sub->add_option("--nominal", o->nominal,
                  "Comma-separated folders whose intrinsics are nominal defaults, not a calibration");
  sub->add_option("--out", o->out, "Also write the JSON here");
  sub->add_option("--overlay-dir", o->overlay_dir, "Write an overlay PNG per frame here");
  IntOption(sub->add_option("--overlay-width", o->overlay_width,
                            "Shrink the overlays to at most this many pixels wide (0: the frame's own size)"),
            NumberRange::Closed(0, 100000));
  sub->add_flag("--overlay-jpeg", o->overlay_jpeg,
                "Write the overlays as JPEG (OpenCV's default quality, 95) instead of PNG");
  sub->add_flag("--json", o->json, "Print the JSON instead of the summary");
  sub->add_flag("--no-object-proposals", o->no_proposals,
                "Where frames have object poses, refine only detections (no grasps from the objects' footprints)");
  sub->add_flag("--no-face-centring", o->no_centring,
                "Leave a grasp where the solver put it along its face (an ablation of the refiner's centring)");
  IntOption(sub->add_option("--restarts", o->b.refine.restarts,
                            "Local solves started again from the global step's next-best points when one ends outside "
                            "force closure (0: an ablation)"),
            NumberRange::Closed(0, 100));
  sub->add_flag("--no-grasp-set", o->no_set,
                "Refine every candidate by the global step and the local solve, not from its object's grasp set "
                "(an ablation)");
  cmds.push_back({sub, [o] {
                    bench::RealBenchOptions& opt = o->b;
                    if (!o->gripper.empty()) opt.refine.gripper = LoadGripper(o->gripper);
                    opt.refine.centre_along_face = !o->no_centring;
                    opt.refine.grasp_set = !o->no_set;
                    opt.object_proposals = !o->no_proposals;
                    opt.draw = !o->overlay_dir.empty();
                    opt.objects_only = !o->all_detections;
                    opt.depth_ranking = o->depth_ranking;
                    for (const std::string& f : NonEmptyPieces(o->nominal, ',')) opt.nominal_folders.insert(f);
                    const pipeline::FrameDetector detect = pipeline::FrameDetectorFor(
                        o->method, o->model, ShippedDataDir() / "models" / "rem" / "model.pt", NetworkDetectors(),
                        o->threshold, o->candidates, &opt.model_px_per_m, &opt.model_scale);
                    if (o->method == "rem") std::cerr << "model scale: " << opt.model_scale << "\n";
                    const bench::RealBenchResult r = bench::RunRealBench(o->dataset, detect, opt);
                    const nlohmann::json j = bench::ToJson(r, opt);
                    for (const bench::RealFrameResult& f : r.frames) {
                      if (f.overlay.empty()) continue;
                      std::string name = f.id;
                      std::replace(name.begin(), name.end(), '/', '_');
                      WriteImageAtomic(
                          std::filesystem::path(o->overlay_dir) / (name + (o->overlay_jpeg ? ".jpg" : ".png")),
                          ShrinkToWidth(f.overlay, o->overlay_width));
                    }
                    if (!o->out.empty()) WriteFileAtomic(o->out, j.dump(2) + "\n");
                    if (o->json) {
                      std::cout << j.dump(2) << "\n";
                      return 0;
                    }
                    std::cout << bench::FormatRealBenchFrames(r) << "total: " << j["total"].dump() << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
