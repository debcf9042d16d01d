// Refinement from files, the work of `grasp refine`: a predictions file's grasps refined against the depth
// (refine/refiner.h), either every image of a dataset (its depth kind and intrinsics, refine/dataset_refine.h) or
// one depth image read through a camera file or an intrinsics file; the result records the gripper and the camera
// it was refined for, what `grasp plan` checks.
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/core/camera_file.h>
#include <grasp/detect/predictions.h>
#include <grasp/pipeline/detect_request.h>
#include <grasp/refine/dataset_refine.h>

namespace grasp::pipeline {

// `grasp refine`'s request (its options by the same names).
struct RefineRequest {
  std::string in;       // the predictions to refine
  std::string dataset;  // refine every image of this dataset ...
  // ... or one depth image, through a camera file or an intrinsics JSON with a depth kind ("z" or "range"); the
  // colour image only for the overlay.
  std::string depth, camera, intrinsics, depth_kind = "z", rgb;
  std::string overlay, overlay_dir;  // overlay PNG (one image), folder of overlays (dataset)
  std::string gripper;               // gripper JSON (empty: the Dobot Magician's kit)
  bool no_grasp_set = false;         // the refiner without its grasp set (RefineOptions::grasp_set: the ablation)
  double mu = 0.5;                   // friction coefficient of the friction-cone test
};

struct RefineResult {
  Predictions refined;  // the input's predictions with grasp3d (and, for one image, the gripper and the camera)
  refine::RefineCounts counts;
};

// The refiner's options a request gives (friction, grasp set, the gripper JSON read). Throws InputError naming it.
refine::RefineOptions RefineOptionsFor(const RefineRequest& request);

// One frame's grasps refined against its depth (RunRefine's one-image part): `depth_m` CV_32F metres as the
// camera's depth kind measures them, `approximate` when the geometry is not to be trusted for planning (nominal
// intrinsics, or range depth read through an intrinsics file); the rectangles refined, in the image's order.
std::vector<GraspRect> RefineFrame(const cv::Mat& depth_m, const CameraFile& camera, bool approximate,
                                   const refine::RefineOptions& opt, ImagePredictions* image,
                                   refine::RefineCounts* counts);

// Runs the request: a dataset's intrinsics note and its unusable images ("warning: ..."), or one image's depth
// ("depth: ...; intrinsics ..."), are said through hooks.note. Throws InputError for options that exclude or need
// each other (the message names them, as the command's), and for files that cannot be read.
RefineResult RunRefine(const RefineRequest& request, const RequestHooks& hooks = {});
// The same for predictions already read (request.in only names them in errors).
RefineResult RunRefineOn(Predictions input, const RefineRequest& request, const RequestHooks& hooks = {});

}  // namespace grasp::pipeline
