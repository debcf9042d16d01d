// `grasp bench real`: detection and refinement on real RGB-D frames from calibrated cameras (rgbd_real/), which have
// no grasp labels: what is measured is geometry.
//   per frame: the table (plane rms, inliers); the objects on it found from depth (refine/tabletop.h) and the
//   detections kept on them (RealBenchOptions::objects_only); the top-1 centre on an object and its closing line leaving
//   that object on both sides (where masks exist); the top-k detections refined: how many end in force closure on
//   the measured surface, how far refinement moved them; time per frame for detection and for refinement (with the
//   scene preparation); the refinement's stability (each grasp the refiner replaced, perturbed `stability_trials`
//   times by sigma_center_px / sigma_angle_deg and refined again: median absolute deviation of the refined centres
//   and angles about their median; the total is the median over those grasps);
//   the same spread over every refined grasp, replaced or not (trials_*, stability_all_*); the refined grasps on
//   objects without duplicates and how many end in force closure (unique_on_object*); time per frame, preparation
//   included (ms_frame);
//   where object poses exist (GraspNet's meta.mat): per object, whether some refined grasp within
//   object_radius_m of its origin is in force closure and passes the Dex-Net baseline's antipodal test.
#pragma once

#include <filesystem>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <grasp/core/frame_folder.h>
#include <grasp/pipeline/scaled_detection.h>
#include <grasp/refine/refiner.h>
#include <grasp/refine/tabletop.h>

namespace grasp::bench {

using pipeline::DetectionScale;
using pipeline::FrameDetector;

struct RealBenchOptions {
  refine::RefineOptions refine;
  int top_k = 5;
  int stability_trials = 10;
  double sigma_center_px = 6.0, sigma_angle_deg = 12.0;
  uint64_t seed = 1;
  double model_px_per_m = 0;  // 0: detect at the frame's own scale
  std::string model_scale;    // where model_px_per_m came from (recorded in the model file or assumed), for the JSON
  double object_radius_m = 0.06;
  // Folders (first path component of a frame's id below the root) whose intrinsics are a model's defaults, not a
  // calibration, whatever their camera files say: their grasps are flagged approximate.
  std::set<std::string> nominal_folders;
  bool draw = false;  // keep an overlay per frame (RealFrameResult::overlay)
  // Keep only detections whose centre lies on an object found on the table from depth (refine/tabletop.h), taken
  // round-robin over the objects (each object's best first, in the order of their best scores); off: the
  // detector's ranking as it stands. The detector's own top-1 is measured either way.
  bool objects_only = true;
  bool depth_ranking = false;  // FrameDetectOptions::depth_ranking (`--depth-ranking`)
  // Where a frame has object poses (GraspNet's meta.mat): also refine refine::FootprintProposals for every object
  // found on the table, reported apart from the detector's (RealObject::*_with_proposals).
  bool object_proposals = true;
  refine::TabletopOptions tabletop;
};

struct RealGrasp {
  GraspRect detected;
  refine::RefinedGrasp refined;
  double moved_px = 0, turned_deg = 0;
  // Where the refiner replaced the input: the stability trials' median absolute deviations, and how many of the
  // trials the refiner replaced in turn.
  std::optional<double> stability_center_mad_px, stability_angle_mad_deg;
  int stability_refined = 0;
  struct Trial {
    GraspRect perturbed, result;
    bool replaced = false, centred = false, force_closure = false;
  };
  std::vector<Trial> stability_trials;  // each perturbed input and what the refiner made of it
  // The same spread over every refined grasp, replaced or not: each trial counts where it lands.
  std::optional<double> trials_center_mad_px, trials_angle_mad_deg;
  // Its refined centre lies on an object (the frame's mask where it has one, else the tabletop segmentation), and
  // it is not a duplicate: no better-ranked grasp of the frame kept so far overlaps it by rotated IoU > 0.5.
  bool on_object = false, duplicate = false;
};

struct RealObject {
  int index = 0;
  int class_id = -1;
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();  // camera frame
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  int grasps_near = 0;
  bool force_closure = false;       // some refined grasp near it is in force closure
  bool antipodal_baseline = false;  // ... and passes the Dex-Net baseline's antipodal test
  // The same from the detections and the objects' footprint proposals together (RealBenchOptions::object_proposals).
  int proposals_near = 0;
  bool force_closure_with_proposals = false, antipodal_baseline_with_proposals = false;
};

struct RealFrameResult {
  std::string folder, id;
  int width = 0, height = 0;
  bool approximate = false;
  double table_rms_mm = 0, table_inliers = 0;
  DetectionScale scale;
  std::vector<RealGrasp> grasps;  // top_k, best first
  int force_closure = 0;
  double prepare_ms = 0, detect_ms = 0, refine_ms = 0;  // refine_ms: all top_k, with prepare_ms
  double grasp_set_ms = 0;  // of refine_ms: building the objects' grasp sets (refine/grasp_set.h), shared by all
  refine::PreparedScene::Timings prepare_stages;                                // prepare_ms by stage
  std::optional<bool> top1_on_object, top1_line_leaves_object;                  // with a mask
  std::optional<bool> refined_top1_on_object, refined_top1_line_leaves_object;  // the top-1 after refinement
  // The grasp `grasp plan` would execute: the first of the refined grasps in force closure (false: none is).
  std::optional<bool> executed_top1_on_object, executed_top1_line_leaves_object;
  std::optional<bool> detector_top1_on_object, detector_top1_line_leaves_object;  // the unfiltered ranking's
  int tabletop_objects = 0;
  std::string tabletop;  // TabletopSegmentation::Summary, or why the ranking was not filtered
  int detections = 0, detections_on_objects = 0;
  std::optional<double> stability_center_mad_px, stability_angle_mad_deg;          // median over its grasps
  std::optional<double> stability_all_center_mad_px, stability_all_angle_mad_deg;  // over every refined grasp
  int unique_on_object = 0, unique_on_object_force_closure = 0;  // grasps on objects, duplicates left out
  std::vector<RealObject> objects;                               // with object poses
  std::string error;  // the frame could not be used (said, not skipped silently)
  // With RealBenchOptions::draw: the colour image with the mask's outlines and object poses (blue), the detections
  // (thin black) and their refinements (green in force closure, red not).
  cv::Mat overlay;
};

struct RealBenchResult {
  std::vector<RealFrameResult> frames;
};

// Every frame below `root` (FindFrames), each subfolder with its own camera files. `detect` ranks rectangles on a
// frame already scaled to the model (ScaleForFrame with options.model_px_per_m).
RealBenchResult RunRealBench(const std::filesystem::path& root, const FrameDetector& detect,
                             const RealBenchOptions& options);
// Its JSON: bench_real_io.h.

}  // namespace grasp::bench
