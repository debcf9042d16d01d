// Detection on one frame from a camera whose intrinsics are known, the chain `grasp detect --camera` and
// `grasp bench real` both run: the table plane (the prepared scene's, or fitted here once on the z depth), the
// pixel scale the model was trained at (scaled_detection.h), the whole frame searched at that scale, the objects on
// the table found from depth (refine/tabletop.h), and the detections on them first (OnObjects).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/core/gripper.h>
#include <grasp/detect/depth_blob_detector.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/predictions.h>
#include <grasp/pipeline/scaled_detection.h>
#include <grasp/refine/refiner.h>
#include <grasp/refine/tabletop.h>

namespace grasp::pipeline {

// The one set of settings of this chain: `grasp detect --camera` and `grasp bench real` both start from these
// defaults, and their options only change what it is told.
struct FrameDetectOptions {
  double model_px_per_m = 0;  // the detector's training scale (pixels per metre at the table); 0: the frame's own
  // What the detector is asked for: up to `detector_candidates` rectangles after NMS scoring at least
  // `detector_threshold` (the best always), so that the ranking on objects has detections to choose from.
  int detector_candidates = 100;
  double detector_threshold = 0;
  bool find_objects = true;  // segment the table's objects (needed by objects_only)
  // Keep only the detections on objects found on the table, those that span one first (SpansObject); when none
  // lies on an object the detector's ranking is kept. Off: the detector's ranking as it stands.
  bool objects_only = true;
  // The spanning rule's gripper opening (the Dobot Magician's kit by default; 0: no width limit) and its margin
  // beyond w/2 at each end of the closing line, in frame pixels.
  double max_opening_m = GripperModel{}.max_opening_m;
  double span_margin_px = 3;
  // How many of the ranked detections a caller keeps (what `grasp detect` writes; 0: all).
  int keep = 20;
  refine::TabletopOptions tabletop;
};

struct FrameDetection {
  DetectionScale scale;
  std::vector<GraspRect> detected;    // the detector's ranking in frame pixels, best first
  std::vector<GraspRect> on_objects;  // OnObjects(detected, *objects)
  std::vector<GraspRect> ranked;      // what is kept (FrameDetectOptions::objects_only), at most `keep`
  SpanRule span;                      // the rule OnObjects used (its width limit at the frame's scale)
  std::optional<refine::TabletopSegmentation> objects;  // unset: not asked for, or no table plane holds
  std::string no_objects;                               // why `objects` is unset when it was asked for
};

// `detect` ranks rectangles on the frame resized to opt.model_px_per_m. With `scene` (refine::PrepareScene of this
// depth), its table plane and heights are used; without, the plane is fitted on the z depth with the default
// options (a frame where none holds gets the median depth's scale and no objects, said in `no_objects`).
FrameDetection DetectFrame(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m, DepthKind kind,
                           const Intrinsics& K, const FrameDetectOptions& opt,
                           const refine::PreparedScene* scene = nullptr);

// The learning-free baseline (detect/depth_blob_detector.h) as a detector of whole frames.
FrameDetector DepthBlobFrameDetector(const DepthBlobOptions& opt = {});

}  // namespace grasp::pipeline
