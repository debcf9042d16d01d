// grasp bench real: detection and refinement on the real frames of calibrated cameras (bench/bench_real.h).
#include <cstdio>
#include <iostream>

#include <opencv2/imgproc.hpp>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/core/gripper.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/image_io.h>
#include <grasp/pipeline/detect_frame.h>
#include <grasp/bench/bench_real_io.h>

namespace grasp::app {

void AddBenchReal(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opt {
    std::string dataset, method = "rem", model, gripper, out, nominal = "gqcnn_primesense", overlay_dir;
    // The detector's request: `grasp detect --camera`'s defaults (pipeline/detect_frame.h).
    int top_k = 5, trials = 10, candidates = pipeline::FrameDetectOptions{}.detector_candidates, restarts = 3;
    double threshold = pipeline::FrameDetectOptions{}.detector_threshold;
    bool json = false, all_detections = false, no_centring = false, overlay_jpeg = false, no_proposals = false;
    int overlay_width = 0;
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
  IntOption(sub->add_option("--top-k", o->top_k, "Detections refined per frame"), NumberRange::Closed(1, 100));
  IntOption(sub->add_option("--trials", o->trials, "Perturbations per frame for the stability measure"),
            NumberRange::Closed(0, 1000));
  RealOption(sub->add_option("--threshold", o->threshold, "Keep detections scoring at least this (the best always)"),
             NumberRange::Closed(0.0, 1.0));
  IntOption(sub->add_option("--candidates", o->candidates, "At most this many detections per frame (after NMS)"),
            NumberRange::Closed(1, 1000));
  sub->add_flag("--all-detections", o->all_detections,
                "Refine the detector's ranking as it stands, not only detections on objects found on the table");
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
  IntOption(sub->add_option("--restarts", o->restarts,
                            "Local solves started again from the global step's next-best points when one ends outside "
                            "force closure (0: an ablation)"),
            NumberRange::Closed(0, 100));
  cmds.push_back(
      {sub, [o] {
         bench::RealBenchOptions opt;
         if (!o->gripper.empty()) opt.refine.gripper = LoadGripper(o->gripper);
         opt.refine.centre_along_face = !o->no_centring;
         opt.refine.restarts = o->restarts;
         opt.object_proposals = !o->no_proposals;
         opt.top_k = o->top_k;
         opt.stability_trials = o->trials;
         opt.draw = !o->overlay_dir.empty();
         opt.objects_only = !o->all_detections;
         for (size_t a = 0; a < o->nominal.size();) {
           const size_t b = std::min(o->nominal.find(',', a), o->nominal.size());
           if (b > a) opt.nominal_folders.insert(o->nominal.substr(a, b - a));
           a = b + 1;
         }
         pipeline::FrameDetector detect;
         if (o->method == "rem") {
           const std::string model =
               o->model.empty() ? (ShippedDataDir() / "models" / "rem" / "model.pt").string() : o->model;
           detect = FrameDetectorWithModel(model, o->threshold, &opt.model_px_per_m, o->candidates, &opt.model_scale);
           std::cerr << "model scale: " << opt.model_scale << "\n";
         } else {
           detect = pipeline::DepthBlobFrameDetector();
         }
         const bench::RealBenchResult r = bench::RunRealBench(o->dataset, detect, opt);
         const nlohmann::json j = bench::ToJson(r, opt);
         for (const bench::RealFrameResult& f : r.frames) {
           if (f.overlay.empty()) continue;
           std::string name = f.id;
           for (char& c : name)
             if (c == '/') c = '_';
           cv::Mat img = f.overlay;
           if (o->overlay_width > 0 && img.cols > o->overlay_width) {
             const double k = static_cast<double>(o->overlay_width) / img.cols;
             cv::resize(f.overlay, img, cv::Size(o->overlay_width, std::max(1, cvRound(img.rows * k))), 0, 0,
                        cv::INTER_AREA);
           }
           WriteImageAtomic(std::filesystem::path(o->overlay_dir) / (name + (o->overlay_jpeg ? ".jpg" : ".png")), img);
         }
         if (!o->out.empty()) WriteFileAtomic(o->out, j.dump(2) + "\n");
         if (o->json) {
           std::cout << j.dump(2) << "\n";
           return 0;
         }
         for (const bench::RealFrameResult& f : r.frames) {
           if (!f.error.empty()) {
             std::printf("%-34s error: %s\n", f.id.c_str(), f.error.c_str());
             continue;
           }
           std::printf("%-34s table %.1f mm, scale %.2f, %d/%zu in force closure", f.id.c_str(), f.table_rms_mm,
                       f.scale.factor, f.force_closure, f.grasps.size());
           if (f.top1_on_object)
             std::printf(", top-1 %s", *f.top1_on_object ? (f.top1_line_leaves_object.value_or(false)
                                                                ? "on an object, line leaves it"
                                                                : "on an object, line inside it")
                                                         : "off the objects");
           if (f.stability_center_mad_px)
             std::printf(", stability %.2f px / %.2f deg", *f.stability_center_mad_px, *f.stability_angle_mad_deg);
           std::printf(", detect %.0f ms, refine %.0f ms\n", f.detect_ms, f.refine_ms);
           std::printf("    %s; %d of %d detections on them\n", f.tabletop.c_str(), f.detections_on_objects,
                       f.detections);
           for (const bench::RealObject& ob : f.objects)
             std::printf(
                 "    object %d (class %d) at (%.0f, %.0f) px: %d detections near, force closure %s, "
                 "Dex-Net antipodal %s; with %d footprint proposals near: %s, %s\n",
                 ob.index, ob.class_id, ob.pixel.x(), ob.pixel.y(), ob.grasps_near, ob.force_closure ? "yes" : "no",
                 ob.antipodal_baseline ? "yes" : "no", ob.proposals_near,
                 ob.force_closure_with_proposals ? "yes" : "no", ob.antipodal_baseline_with_proposals ? "yes" : "no");
         }
         const nlohmann::json& t = j["total"];
         std::cout << "total: " << t.dump() << "\n";
         return 0;
       }});
}

}  // namespace grasp::app
