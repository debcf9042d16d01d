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
#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/predictions.h>
#include <grasp/pipeline/scaled_detection.h>
#include <grasp/refine/refiner.h>
#include <grasp/refine/tabletop.h>

namespace grasp::pipeline {

struct FrameDetectOptions {
  double model_px_per_m = 0;  // the detector's training scale (pixels per metre at the table); 0: the frame's own
  bool find_objects = true;   // segment the table's objects (needed by objects_only)
  // Keep only the detections on objects found on the table, those whose closing line spans one first; when none
  // lies on an object the detector's ranking is kept. Off: the detector's ranking as it stands.
  bool objects_only = true;
  refine::TabletopOptions tabletop;
};

struct FrameDetection {
  DetectionScale scale;
  std::vector<GraspRect> detected;                      // the detector's ranking in frame pixels, best first
  std::vector<GraspRect> on_objects;                    // OnObjects(detected, *objects)
  std::vector<GraspRect> ranked;                        // what is kept (see FrameDetectOptions::objects_only)
  std::optional<refine::TabletopSegmentation> objects;  // unset: not asked for, or no table plane holds
  std::string no_objects;                               // why `objects` is unset when it was asked for
};

// `detect` ranks rectangles on the frame resized to opt.model_px_per_m. With `scene` (refine::PrepareScene of this
// depth), its table plane and heights are used; without, the plane is fitted on the z depth with the default
// options (a frame where none holds gets the median depth's scale and no objects, said in `no_objects`).
FrameDetection DetectFrame(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m, DepthKind kind,
                           const Intrinsics& K, const FrameDetectOptions& opt,
                           const refine::PreparedScene* scene = nullptr);

}  // namespace grasp::pipeline
