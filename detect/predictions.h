// The predictions format, shared by every stage that emits rectangles (read and written by predictions_io.h):
//   {"format": "grasp-predictions/1", "images": [{"id": "pcd0100", "grasps": [{"x":..,"y":..,"theta":..,"w":..,"h":..,"score":..}, ...]}, ...]}
// Pixels of the original image; theta in radians, the closing direction's angle from +x, counter-clockwise on
// screen (theta = atan2(-dy, dx) with y down); w along theta; grasps ranked best first. A grasp may carry a
// detector's "candidate" flag, the depth ranking's "depth_rank", and a refiner's "input", "grasp3d" and "refine_report" (read typed, checked, and
// named by their JSON pointer when malformed); other fields on an image or a grasp are kept as they are when a file
// is read and written.
// Files without "format" (written before it) are read as this format; another format is an InputError.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <grasp/core/camera_file.h>
#include <grasp/core/gripper.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/grasp_record.h>

namespace grasp {

inline constexpr const char* kPredictionsFormat = "grasp-predictions/1";

// One grasp of the format, typed: what each stage adds is a member of its own (the rectangle and score from the
// detector, its candidate flag, and after refinement the input rectangle, the refiner's record and report);
// `extra_json` holds any other field of the grasp object, kept as it is: the JSON text of an object of those
// fields (empty: none), read and written by predictions_io.h.
// "depth_rank": what the ranking with the depth measured of a detection (pipeline/depth_ranking.h): the object
// under its centre (the tabletop segmentation's label), whether the rectangle spans it (the spanning rule: those
// first), the object's extent along the closing line through the centre, the centre's offset from that extent's
// middle, the object's narrowest extent through the centre (pixels), and the combined score the order follows.
struct DepthRankRecord {
  int object = 0;
  bool spans = false;
  double extent_px = 0, offset_px = 0, narrowest_px = 0, score = 0;
};

struct PredictedGrasp {
  GraspRect rect;
  std::optional<bool> candidate;              // "candidate": the detector's score reached its threshold
  std::optional<DepthRankRecord> depth_rank;  // "depth_rank"
  std::optional<GraspRect> input;             // "input": the rectangle before refinement (its score: rect's)
  std::optional<Grasp3DRecord> grasp3d;       // "grasp3d" (grasp_record_io.h)
  std::optional<RefineReport> refine_report;  // "refine_report"
  std::string extra_json;
};

struct ImagePredictions {
  std::string id;
  std::vector<PredictedGrasp> grasps;
  std::string extra_json;  // the image object's other fields, as PredictedGrasp's
};

struct Predictions {
  std::vector<ImagePredictions> images;
  // What the grasps were refined for, written by grasp refine (top-level "gripper" and "camera", the formats of
  // core/gripper.h and core/camera_file.h): the gripper, and the camera the depth was read with when one camera was
  // given (--camera, or --intrinsics as a camera file with only those). A detector's file has neither; grasp plan
  // plans for the recorded gripper and refuses another one.
  std::optional<GripperModel> gripper;
  std::optional<CameraFile> camera;
  const ImagePredictions* Find(const std::string& id) const;
};

// A dataset's positive rectangles as predictions (each turned about its centre by rotate_rad), for checking a
// scorer or an upper bound.
struct Dataset;
Predictions GroundTruthPredictions(const Dataset& ds, double rotate_rad = 0);
// Ranked rectangles (best first) as one image's predictions, each marked "candidate" when its score reaches
// `threshold` (a detector's output: grasp detect, the study's test predictions).
ImagePredictions RankedPredictions(const std::string& id, const std::vector<GraspRect>& ranked, double threshold);

}  // namespace grasp
