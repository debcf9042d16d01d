// Detection at the pixel scale a model was trained at. A network learns objects at the size its training frames
// showed them: Cornell's Kinect saw the table from about 1.2 m with a 585 px focal length (about 490 pixels per
// metre at the table); a RealSense 0.45 m above a table with a 630 px focal length shows the same object three times
// as many pixels wide. A frame from a camera whose intrinsics are known is therefore resized by
// model_px_per_m / (f / z_table) before the whole frame is searched, and the rectangles are mapped back to the
// original frame's pixels. Frames without intrinsics (Cornell) keep the scale they come at (factor 1).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/refine/depth_geometry.h>
#include <grasp/refine/tabletop.h>

namespace grasp::pipeline {

// Any detector of whole frames: colour (CV_8UC3) and depth (CV_32F metres) in, ranked rectangles out (best first).
using FrameDetector = std::function<std::vector<GraspRect>(const cv::Mat& bgr, const cv::Mat& depth_m)>;

struct DetectionScale {
  double factor = 1.0;                   // frame pixels -> detector pixels
  std::optional<double> frame_px_per_m;  // f / z_table of the frame (unset without intrinsics)
  std::optional<double> table_distance_m;
  double model_px_per_m = 0;
  std::string how;  // a line for people: what was measured and used
};

// The table's distance along the optical axis from a robust plane fit (refine::FitTablePlane); the median valid
// depth when no plane holds enough of the frame. `how` says which.
// With `known`, that plane (a scene's, already fitted) is used instead of fitting one again.
double TableDistanceAlongAxis(const cv::Mat& depth_m, const Intrinsics& K, std::string* how,
                              const refine::TablePlaneResult* known = nullptr);

// The frame's pixels per metre at the table (f / z_table, TableDistanceAlongAxis) with the distance, no resize
// (factor 1); `how` says how the distance was found.
DetectionScale FrameScale(const cv::Mat& depth_m, const Intrinsics& K, const refine::TablePlaneResult* known = nullptr);
// The factor for a frame seen through `K` (model_px_per_m > 0); clamped to [0.2, 5] (a frame further from 1 than
// that is not a table scene at a usable scale, and the clamp is said in `how`).
DetectionScale ScaleForFrame(const cv::Mat& depth_m, const Intrinsics& K, double model_px_per_m,
                             const refine::TablePlaneResult* known = nullptr);

// Resizes the frame by `scale.factor` (colour: area averaging; depth: nearest, so no depth between an object and
// the table is invented), detects, and maps the rectangles back (centre, w and h divided by the factor).
std::vector<GraspRect> DetectAtScale(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                                     double factor);

// The frame searched at every factor of `levels` (DetectAtScale), the rectangles of every level in the frame's
// pixels joined, best first, and the duplicates across levels removed (RotatedNms: overlapping by more than 0.3
// at an angle within 30 degrees), at most `max_candidates`. Each detection's score is its confidence less
// `prior_per_octave` per halving or doubling of its level (|log2 f|): a network trained at one scale is
// over-confident at others, and the frame's own scale is the likeliest. *level_of_best (when given) is the factor
// the best detection came from.
std::vector<GraspRect> DetectPyramid(const FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                                     const std::vector<double>& levels, int max_candidates, double prior_per_octave,
                                     double* level_of_best = nullptr);

// The objects on the table of a frame seen through calibrated `K` (refine::SegmentTabletop, from depth alone: the
// heights above the fitted table plane, holes filled). Throws InputError when no table plane holds (FitTablePlane).
// With `known`, that plane is used instead of fitting one: it must be fitted on the frame's z depth
// (refine::ToZDepth of `depth_m`; the same thing for a z camera).
refine::TabletopSegmentation SegmentFrame(const cv::Mat& depth_m, DepthKind kind, const Intrinsics& K,
                                          const refine::TabletopOptions& opt = {},
                                          const refine::TablePlaneResult* known = nullptr);

// When a detection spans an object: along its closing direction, every pixel from w/2 to w/2 + `margin_px` at both
// ends of its closing line lies off the object (the object, as its labels show it, fits between the open jaws with
// room for the fingers' tips), and its w is no wider than the gripper opens (`max_width_px`, the opening at the
// frame's scale; 0: no limit).
// One rule for the ranking on objects (OnObjects) and for the benchmark's checks against masks (bench real).
struct SpanRule {
  double margin_px = 3;
  double max_width_px = 0;
};
// The rule for a gripper opening `max_opening_m` wide, on a frame of `px_per_m` pixels per metre at the table (no
// width limit when either is not positive).
SpanRule SpanRuleFor(double max_opening_m, double px_per_m, double margin_px = 3);
// Whether g spans the object `label`, with `label_at(x, y)` the label of the pixel at (x, y) (out of the frame: 0).
bool SpansObject(const GraspRect& g, const std::function<int(double, double)>& label_at, int label,
                 const SpanRule& rule);
bool SpansObject(const GraspRect& g, const refine::TabletopSegmentation& seg, int label, const SpanRule& rule);

// The detections whose centre lies on an object of `seg`: first those that span that object (SpansObject), then
// the others, each group round-robin over the objects (every object's best, in the order of those scores, then
// every object's second best, and so on). Detections off the objects are left out. Nothing here is learned or
// looks at masks.
std::vector<GraspRect> OnObjects(const std::vector<GraspRect>& ranked, const refine::TabletopSegmentation& seg,
                                 const SpanRule& rule);

}  // namespace grasp::pipeline
