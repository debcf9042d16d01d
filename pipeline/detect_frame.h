// Detection on one frame, the one chain every detecting verb runs: `grasp detect` (one frame with or without a
// camera file, or every sample of a dataset), `grasp bench real`, `grasp study`'s test parts and `grasp demo`.
// With a camera (a camera file, or a dataset's intrinsics.json): the table plane (the prepared scene's, or fitted
// here once on the z depth), the pixel scale the model was trained at (scaled_detection.h; a camera file's frames
// only), the whole frame searched at that scale, the objects on the table found from depth (refine/tabletop.h),
// optionally ranked with the depth (depth_ranking.h), and those on them first (OnObjects). Without one, the detector's ranking
// on the frame as it comes: through an estimated or assumed pinhole the objects were measured to order Cornell's
// frames worse than the detector does (docs/detection.md, "One detection chain").
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/core/gripper.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/depth_blob_detector.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/predictions.h>
#include <grasp/pipeline/depth_ranking.h>
#include <grasp/pipeline/scaled_detection.h>
#include <grasp/refine/refiner.h>
#include <grasp/refine/tabletop.h>

namespace grasp::pipeline {

// The one set of settings of this chain: `grasp detect --camera` and `grasp bench real` both start from these
// defaults, and their options only change what it is told.
struct FrameDetectOptions {
  double model_px_per_m = 0;  // the detector's training scale (pixels per metre at the table); 0: the frame's own
  // The frame's resize, given (each excludes the other; either overrides the camera's choice and the pyramid):
  // `scale` the factor itself (`--scale`), `frame_px_per_m` the frame's pixels per metre at the table
  // (`--px-per-m`: the factor model_px_per_m / frame_px_per_m). 0: not given.
  double scale = 0, frame_px_per_m = 0;
  // Without a camera: the factors the frame is searched at. One: that factor; several: a pyramid, every level
  // searched and the detections joined (DetectPyramid), each detection's score less `pyramid_prior` per octave of
  // its level. Empty: 1. The default levels (half-octave steps over 0.5-1.41) and prior were chosen on the scale
  // study's validation parts (docs/detection.md, "Scale without a camera").
  std::vector<double> pyramid = {0.5, 0.71, 1, 1.41};
  double pyramid_prior = 0.05;
  // Levels that would make the frame's longer side more than this many pixels are left out, the network's memory
  // growing with the input's area (a 1280 x 720 frame is searched up to 1.41; 640 x 480 at level 2 peaks at about
  // 390 MB); when every level is, the smallest is kept.
  int pyramid_max_side_px = 2048;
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
  // Rank the detections on objects with the depth (depth_ranking.h) before the spanning and the round-robin
  // (`--depth-ranking`); off: the detector's order. Off by default: on held-out synthetic scenes and Cornell's
  // validation parts its penalties, weights chosen on other scenes, did not rank better than the detector's
  // confidence (docs/detection.md, "Ranking with the depth").
  bool depth_ranking = false;
  DepthRankOptions depth;
  // How many of the ranked detections a caller keeps (what `grasp detect` writes; 0: all).
  int keep = 20;
  refine::TabletopOptions tabletop;
};

struct FrameDetection {
  DetectionScale scale;
  std::vector<GraspRect> detected;    // the detector's ranking in frame pixels, best first
  std::vector<GraspRect> on_objects;  // OnObjects(detected, *objects)
  std::vector<GraspRect> ranked;      // what is kept (FrameDetectOptions::objects_only), at most `keep`
  // With the depth ranking and objects found: what the depth says of each of `ranked` (else empty).
  std::vector<DepthFeatures> ranked_depth;
  SpanRule span;  // the rule OnObjects used (its width limit at the frame's scale)
  std::optional<refine::TabletopSegmentation> objects;  // unset: not asked for, or no table plane holds
  std::string no_objects;                               // why `objects` is unset when it was asked for
};

// `detect` ranks rectangles on the frame resized to opt.model_px_per_m. With `scene` (refine::PrepareScene of this
// depth), its table plane and heights are used; without, the plane is fitted on the z depth with the default
// options (a frame where none holds gets the median depth's scale and no objects, said in `no_objects`).
// A frame's camera, when a camera file gives it.
struct FrameCamera {
  Intrinsics K;
  DepthKind kind = DepthKind::kZ;
};

// With `camera` unset and no `geometry` for the frame's size: the detector's ranking on the frame as it comes (no
// resize, no objects; `no_objects` says so). `geometry` (a dataset's intrinsics.json, DatasetGeometry) is a camera
// for the objects but not for the scale: a dataset's frames are searched as they come.
FrameDetection DetectFrame(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                           const FrameCamera* camera, const FrameDetectOptions& opt,
                           const refine::PreparedScene* scene = nullptr, const FrameCamera* geometry = nullptr);

// The camera of a dataset's frames, which come without camera files: its intrinsics.json (with the dataset's depth
// kind; unknown: z), else none. `note` says which.
std::optional<FrameCamera> DatasetGeometry(const Dataset& ds, std::string* note = nullptr);

// The frame's detections as a predictions entry under `id`: what is kept (FrameDetection::ranked), each marked
// "candidate" when its score reaches `threshold` and with its "depth_rank" when the depth ranked it; with `scores_are_confidences` false (the depth-blob baseline,
// whose scores are no confidences) without the candidate flag.
ImagePredictions FramePredictions(const std::string& id, const FrameDetection& d, double threshold,
                                  bool scores_are_confidences = true);

// One sample of a dataset through DetectFrame with its dataset's `geometry` (DatasetGeometry); throws InputError
// naming an image that cannot be read.
ImagePredictions DetectSample(const FrameDetector& detect, const Sample& s, const std::optional<FrameCamera>& geometry,
                              const FrameDetectOptions& opt, double threshold, bool scores_are_confidences = true);

// Every sample of `ds` through DetectSample (DatasetGeometry once); `note`, when given, says how the frames are
// scaled and where their objects came from ("scale: …; …") (no camera: a dataset's frames have no camera file), as predictions;
// a sample whose depth or colour cannot be read gets an empty entry and a warning naming it.
Predictions DetectDataset(const FrameDetector& detect, const Dataset& ds, const FrameDetectOptions& opt,
                          double threshold, bool scores_are_confidences = true,
                          std::vector<Warning>* warnings = nullptr, std::string* note = nullptr);

// The learning-free baseline (detect/depth_blob_detector.h) as a detector of whole frames.
FrameDetector DepthBlobFrameDetector(const DepthBlobOptions& opt = {});

}  // namespace grasp::pipeline
