// Values at every edge (issue 13): for each input file kind, a valid seed file, and for every value and every key
// in it: a wrong JSON type, the key removed, 1e999 and -1e999 (beyond a double: JSON has no infinity), the literal
// NaN (no JSON at all), the value negated, zero and 1e10. The reader either accepts the file, where the table of
// documented meanings below says so, or throws InputError whose message starts with "FILE: /pointer" naming the
// mutated value or one of its ancestors. Never another exception, never a message without the file and pointer.
// The text readers (Cornell rectangles, Jacquard lines, the supplement's annotations) get the same values in each
// number of a line, and name "FILE:LINE".
#include <fnmatch.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <iostream>
#include <set>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_util.h"
#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/calibration_plan.h>
#include <grasp/calibrate/calibration_plan_io.h>
#include <grasp/calibrate/recording.h>
#include <grasp/calibrate/recording_io.h>
#include <grasp/core/camera.h>
#include <grasp/core/camera_file.h>
#include <grasp/core/camera_file_io.h>
#include <grasp/core/camera_io.h>
#include <grasp/core/gripper.h>
#include <grasp/core/gripper_io.h>
#include <grasp/core/json_io.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/eval.h>
#include <grasp/detect/eval_io.h>
#include <grasp/detect/predictions.h>
#include <grasp/detect/predictions_io.h>
#include <grasp/detect/split.h>
#include <grasp/detect/split_io.h>
#include <grasp/pipeline/targets.h>
#include <grasp/detect/grasp_record_io.h>
#include <grasp/pipeline/targets_io.h>
#include <grasp/refine/dataset_refine.h>
#include <grasp/sim/synth.h>
#include <grasp/sim/synth_io.h>
#ifdef GRASP_EDGE_WITH_NET
#include <grasp/detect/net/config.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/trainer.h>
#include <grasp/detect/net/trainer_io.h>
#endif

namespace grasp {
namespace {

using nlohmann::json;

enum class M {
  kString,
  kNumber,
  kObject,
  kArray,
  kBool,
  kNull,
  kRemoved,
  kInf,
  kNegInf,
  kNaN,
  kNegative,
  kZero,
  kHuge
};

const char* Name(M m) {
  switch (m) {
    case M::kString:
      return "a string";
    case M::kNumber:
      return "a number";
    case M::kObject:
      return "an object";
    case M::kArray:
      return "an array";
    case M::kBool:
      return "a bool";
    case M::kNull:
      return "null";
    case M::kRemoved:
      return "removed";
    case M::kInf:
      return "1e999";
    case M::kNegInf:
      return "-1e999";
    case M::kNaN:
      return "NaN";
    case M::kNegative:
      return "negated";
    case M::kZero:
      return "0";
    case M::kHuge:
      return "1e10";
  }
  return "?";
}

// Any value at all (a field kept as written, or not read). 1e999, -1e999 and NaN are never allowed: they are not
// JSON, and the file is refused as a whole wherever they stand.
const std::set<M> kAll = {M::kString, M::kNumber,  M::kObject,   M::kArray, M::kBool,
                          M::kNull,   M::kRemoved, M::kNegative, M::kZero,  M::kHuge};
const std::set<M> kRemoved = {M::kRemoved};
const std::set<M> kZero = {M::kZero};
const std::set<M> kSign = {M::kNegative, M::kZero};  // a value of either sign, zero included
const std::set<M> kHuge = {M::kHuge};
const std::set<M> kNull = {M::kNull};

// A value the format gives a meaning to: the reader accepts it. Each segment of `pointer` is a shell pattern of one
// segment ("*", "z_*_mm", "[0-2]"); a final "**" matches the whole subtree below.
struct Allowed {
  const char* reader;
  const char* pointer;
  std::set<M> mutations;
  const char* why;
};

// The documented meanings: every accepted mutation must be one of these, and every entry must be used. Reader
// "rec+cal" stands for both the recording and the calibration (the sub-objects they share).
const std::vector<Allowed> kTable = {
    // Optional keys (their documented defaults apply).
    {"camera", "/distortion", kRemoved, "optional: absent = no distortion"},
    {"camera", "/depth_scale_m_per_unit", kRemoved, "optional: the file type's default (PNG mm, float m)"},
    {"camera", "/depth_kind", kRemoved, "optional: z"},
    {"camera", "/intrinsics", kRemoved, "optional: calibrated"},
    {"camera", "/format", kRemoved, "optional: today's intrinsics files are camera files"},
    {"camera", "/source_of_K", {M::kRemoved, M::kString}, "a text note: kept, not read"},
    {"camera", "/distortion/*", kSign, "coefficients of either sign; 0 = none"},
    {"gripper", "/*", kRemoved, "every key optional (formats.md lists the defaults)"},
    {"gripper", "/clearance_m", kZero, "0: no margin wanted beside the object"},
    {"predictions", "/format", kRemoved, "files written before the version key have none"},
    {"predictions", "/images/*/grasps", kRemoved, "an image without grasps is a miss"},
    {"predictions",
     "/images/*/grasps/*/score",
     {M::kRemoved, M::kNegative, M::kZero},
     "optional ranking key of any sign"},
    {"predictions", "/images/*/grasps/*/x", kSign, "a rectangle may reach past the image's edge"},
    {"predictions", "/images/*/grasps/*/y", kSign, "a rectangle may reach past the image's edge"},
    {"predictions", "/images/*/grasps/*/theta", kSign, "any angle, wrapped into [0, pi)"},
    {"predictions", "/images/*/grasps/*/candidate", kRemoved, "optional: the detector's flag, read as a boolean"},
    {"predictions", "/images/*/note", kAll, "other fields are kept as written, not read"},
    {"refined", "/images/*/grasps/*/refine_report", kRemoved, "optional: the solver's report"},
    {"refined", "/images/*/grasps/*/refine_report/*", kRemoved, "every key of the report optional"},
    {"refined", "/images/*/grasps/*/refine_report/cost_final", kZero, "a cost of zero: an exact fit"},
    {"refined", "/images/*/grasps/*/input", kRemoved, "optional: the rectangle before refinement"},
    {"refined", "/images/*/grasps/*/input/x", kSign, "a rectangle may reach past the image's edge"},
    {"refined", "/images/*/grasps/*/input/y", kSign, "a rectangle may reach past the image's edge"},
    {"refined", "/images/*/grasps/*/input/theta", kSign, "any angle, wrapped into [0, pi)"},
    {"refined", "/images/*/grasps/*/grasp3d", kRemoved, "a grasp without grasp3d is not refined (plan says so)"},
    {"refined", "/images/*/grasps/*/grasp3d/feasible", kRemoved, "absent flags read as false"},
    {"refined", "/images/*/grasps/*/grasp3d/force_closure", kRemoved, "absent flags read as false"},
    {"refined", "/images/*/grasps/*/grasp3d/approximate", kRemoved, "absent flags read as false (older files)"},
    {"refined", "/images/*/grasps/*/grasp3d/infeasible_reason", kRemoved, "only an infeasible grasp has one"},
    {"refined",
     "/images/*/grasps/*/grasp3d/grasp_height_mm",
     {M::kRemoved, M::kNegative, M::kZero},
     "optional (NaN: the table unknown); either sign where no object is under the jaws"},
    {"refined",
     "/images/*/grasps/*/grasp3d/approach_depth_mm",
     {M::kRemoved, M::kNegative, M::kZero},
     "optional (0); either sign where no object is under the jaws"},
    {"refined", "/images/*/grasps/*/grasp3d/contacts_m", kRemoved, "optional: the centre"},
    {"refined", "/images/*/grasps/*/grasp3d/quality", kRemoved, "optional: a reader takes what is there"},
    {"refined", "/images/*/grasps/*/grasp3d/quality/*", kRemoved, "optional: 0"},
    {"refined", "/images/*/grasps/*/grasp3d/quality/antipodal_angle_deg", kZero, "0: perfectly antipodal"},
    {"refined", "/images/*/grasps/*/grasp3d/quality/edge_distance_mm", kZero, "0: the contacts on the edge"},
    {"refined", "/images/*/grasps/*/grasp3d/quality/clearance_mm", kSign, "negative: a collision"},
    {"refined", "/images/*/grasps/*/grasp3d/center_m/0", kSign, "a position in the camera frame"},
    {"refined", "/images/*/grasps/*/grasp3d/center_m/1", kSign, "a position in the camera frame"},
    {"refined", "/images/*/grasps/*/grasp3d/contacts_m/*/0", kSign, "a position in the camera frame"},
    {"refined", "/images/*/grasps/*/grasp3d/contacts_m/*/1", kSign, "a position in the camera frame"},
    {"refined", "/images/*/grasps/*/grasp3d/contacts_m/*/2", kSign, "a position (a contact is not checked)"},
    // A non-zero component of a unit vector negated is another unit vector (the planner checks the directions).
    {"refined", "/images/*/grasps/*/grasp3d/closing_axis/0", {M::kNegative}, "a unit vector of any direction"},
    {"refined", "/images/*/grasps/*/grasp3d/approach/1", {M::kNegative}, "a unit vector of any direction"},
    {"refined", "/images/*/grasps/*/grasp3d/approach/2", {M::kNegative}, "a unit vector of any direction"},
    {"refined", "/format", kRemoved, "files written before the version key have none"},
    {"refined", "/images/*/grasps", kRemoved, "an image without grasps is a miss"},
    {"refined", "/images/*/grasps/*/score", {M::kRemoved, M::kNegative, M::kZero}, "optional ranking key of any sign"},
    {"refined", "/images/*/grasps/*/x", kSign, "a rectangle may reach past the image's edge"},
    {"refined", "/images/*/grasps/*/y", kSign, "a rectangle may reach past the image's edge"},
    {"refined", "/images/*/grasps/*/theta", kSign, "any angle, wrapped into [0, pi)"},
    {"split", "/seed", {M::kZero, M::kHuge}, "a seed is any integer in [0, 2^64)"},
    {"split", "/val_fraction", kZero, "0: no validation part"},
    {"eval", "/split", kNull, "null: scored without a split (all images as one set)"},
    {"eval", "/split/seed", {M::kZero, M::kHuge}, "a seed is any integer in [0, 2^64)"},
    {"eval", "/mean/**", kAll, "recomputed from the counts on reading"},
    {"eval", "/mean", kAll, "recomputed from the counts on reading"},
    {"eval", "/std/**", kAll, "recomputed from the counts on reading"},
    {"eval", "/std", kAll, "recomputed from the counts on reading"},
    {"eval", "/folds/*/accuracy/**", kAll, "recomputed from the counts on reading"},
    {"eval", "/folds/*/accuracy", kAll, "recomputed from the counts on reading"},
    {"eval", "/folds/*/fold", kSign, "0 is a fold; -1 (0 negated): all images as one set"},
    {"eval", "/folds/*/missing", kZero, "no image without a prediction"},
    {"eval", "/folds/*/correct/*", kZero, "no image correct"},
    // Recordings and calibrations (the same sub-objects in both).
    {"rec+cal", "/distortion/*", kSign, "coefficients of either sign; 0 = none"},
    {"rec+cal", "/distortion", kRemoved, "optional: no distortion"},
    {"rec+cal", "/arm", kRemoved, "optional: a generic 6-dof arm"},
    {"rec+cal", "/arm/geometry", kRemoved, "a Dobot Magician's nominal geometry"},
    {"rec+cal", "/arm/geometry/*", kRemoved, "every key optional: the Magician's value"},
    {"rec+cal", "/arm/geometry/limits_deg/*", kRemoved, "every key optional: the Magician's value"},
    {"rec+cal", "/arm/geometry/*_offset_*", kSign, "an offset of either sign"},
    {"rec+cal", "/arm/geometry/j2_axis_height_mm", kSign, "a height of either sign"},
    {"rec+cal", "/arm/geometry/limits_deg/*/*", kZero, "a joint limit of either sign"},
    {"rec+cal", "/arm/geometry/limits_deg/j[23]/0", {M::kNegative}, "a joint limit of either sign (below max)"},
    {"calibration", "/*/[0-2]/3", kSign, "a translation of either sign"},
    {"recording", "/views/*/base_from_flange/[0-2]/3", kSign, "a translation of either sign"},
    {"recording", "/marker/[crsmd]*", kRemoved, "marker keys optional but kind (calibrate/markers.h defaults)"},
    {"recording", "/facts", kRemoved, "optional: no facts"},
    {"recording", "/facts/*", kRemoved, "every fact optional"},
    {"recording", "/facts/marker_z_in_flange_m", kSign, "a height in the flange frame, either sign"},
    {"recording", "/facts/table_plane/z_in_base_m", kSign, "a height in the base frame, either sign"},
    {"recording", "/facts/table_plane/sigma_m", kRemoved, "optional: 1 mm"},
    {"recording", "/facts/table_plane/plane_in_camera/normal/*", kSign, "a direction (normalised on reading)"},
    {"recording", "/facts/table_plane/plane_in_camera/offset_m", kSign, "a plane's offset, either sign"},
    {"recording", "/facts/touched_points/*/sigma_m", kRemoved, "optional: 1 mm"},
    {"recording", "/facts/touched_points/*/p_in_*/*", kSign, "a position, either sign"},
    {"recording", "/views/*/name", kRemoved, "optional: the view's index"},
    {"recording", "/views/*/joints_deg", kRemoved, "optional"},
    {"recording", "/views/*/joints_deg/*", kSign, "a joint angle, either sign"},
    {"recording", "/views/*/dobot/*", kSign, "a position or angle, either sign"},
    {"recording", "/views/*/image", kRemoved, "optional where corners are stored"},
    {"recording", "/views/1/corners", kRemoved, "view 1 has an image to detect them in"},
    {"recording", "/views/*/depth", kRemoved, "optional"},
    {"recording", "/views/*/corners/*/id", kZero, "corner 0"},
    {"recording", "/views/*/corners/*/u", kZero, "a corner on the image's border"},
    {"recording", "/views/*/corners/*/v", kZero, "a corner on the image's border"},
    {"recording", "/truth/**", kAll, "synthetic recordings only: the ground truth, not read by calibrate"},
    {"recording", "/truth", kAll, "synthetic recordings only: the ground truth, not read by calibrate"},
    {"calibration", "/table_plane_in_base", {M::kRemoved, M::kNull}, "optional: no table plane"},
    {"calibration", "/table_plane_in_base/normal/*", kSign, "a direction (normalised on reading)"},
    {"calibration", "/table_plane_in_base/offset_m", kSign, "a plane's offset, either sign"},
    {"calibration", "/stddev", kRemoved, "a report: optional"},
    {"calibration", "/stddev/*", {M::kRemoved, M::kZero}, "a report: 0 for a parameter known exactly"},
    {"calibration", "/rms_px", {M::kRemoved, M::kZero}, "a report: optional; 0 on exact data"},
    {"calibration", "/rms_mm", {M::kRemoved, M::kZero}, "a report: optional; 0 on exact data"},
    {"calibration", "/loo", {M::kRemoved, M::kNull}, "a report: optional"},
    {"calibration", "/loo/*", kZero, "a report: 0 on exact data"},
    {"calibration", "/loo/per_view", kRemoved, "a report: optional"},
    {"calibration", "/loo/per_view/*/*", kZero, "a report: 0 on exact data"},
    {"calibration", "/observability", kRemoved, "a report: optional (observable)"},
    {"calibration", "/observability/*", kRemoved, "a report: optional"},
    {"calibration",
     "/observability/eigenvalues/*",
     {M::kNegative, M::kZero, M::kHuge},
     "a report: any finite value, of any magnitude"},
    {"calibration",
     "/observability/condition",
     {M::kNegative, M::kZero, M::kHuge},
     "a report: any finite value (a condition of 1e12 is a finding)"},
    {"calibration", "/solver/**", kAll, "a free-form report"},
    {"calibration", "/solver", kAll, "a free-form report"},
    {"targets", "/calibration", kRemoved, "optional: where the calibration came from"},
    {"targets", "/refined", kRemoved, "optional: where the grasps came from"},
    {"targets", "/frame", kAll, "words on the units: for people, not read"},
    {"targets", "/summary/**", kAll, "recomputed from the grasps on reading"},
    {"targets", "/summary", kAll, "recomputed from the grasps on reading"},
    {"targets", "/options", kRemoved, "optional: the defaults"},
    {"targets", "/options/*", kRemoved, "optional: the defaults"},
    {"targets", "/options/max_*", kZero, "0: only a vertical approach, only a horizontal closing axis"},
    {"targets", "/options/*_height_mm", kZero, "0: no height above the grasp"},
    {"targets", "/options/gripper/*", kRemoved, "the gripper's keys: every one optional"},
    {"targets", "/options/gripper/clearance_m", kZero, "0: no margin wanted beside the object"},
    {"targets", "/options/gripper_closing_angle_deg", kSign, "an angle, either sign"},
    {"targets", "/options/table_clearance_mm", kZero, "0: the fingers may touch the table"},
    {"targets", "/options/workspace/z_min_mm", kSign, "a height in the base frame, either sign"},
    {"targets", "/options/workspace/z_max_mm", kZero, "a height in the base frame, above z_min_mm"},
    {"targets", "/options/workspace/radius_min_mm", kZero, "0: up to the base axis"},
    {"targets", "/images/*/best", kAll, "recomputed on reading: the first planned grasp"},
    {"targets", "/images/*/grasps/*/index", {M::kRemoved, M::kZero}, "optional (the position); 0 the best"},
    {"targets", "/images/*/grasps/*/rect", kRemoved, "optional: what execution does not need"},
    {"targets", "/images/*/grasps/*/rect/[xy]", kSign, "a rectangle may reach past the image's edge"},
    {"targets", "/images/*/grasps/*/rect/theta", kSign, "an angle of either sign (radians)"},
    {"targets", "/images/*/grasps/*/rect/score", kSign, "a ranking key of any sign"},
    {"targets", "/images/*/grasps/*/reasons", kRemoved, "optional: none (a planned grasp)"},
    {"targets", "/images/*/grasps/*/in_base", kRemoved, "optional: what execution does not need"},
    {"targets",
     "/images/*/grasps/*/in_base/*",
     {M::kRemoved, M::kNegative, M::kZero},
     "optional; a tilt of either sign"},
    {"targets", "/images/*/grasps/*/in_base/*/*", kSign, "a position or a direction's component, either sign"},
    {"targets", "/images/*/grasps/*/tool_r_deg", {M::kRemoved, M::kNull}, "optional; null: no yaw choice works"},
    {"targets", "/images/*/grasps/*/gripper", kRemoved, "optional: what execution does not need"},
    {"targets", "/images/*/grasps/*/gripper/*", kRemoved, "optional: what execution does not need"},
    {"targets", "/images/*/grasps/*/gripper/[mo]*_mm", kZero, "a width: zero or positive"},
    {"targets", "/images/*/grasps/*/gripper/side_margin_mm", kSign, "negative when the object does not fit"},
    {"targets", "/images/*/grasps/*/gripper/command", kAll, "words: for people, not read"},
    {"targets",
     "/images/*/grasps/*/fingers_above_table_mm",
     {M::kRemoved, M::kNull, M::kNegative, M::kZero},
     "optional (null: the table unknown); its sign is what execution checks"},
    {"targets", "/images/*/grasps/*/waypoints/*/*_mm", kSign, "a position in the base frame, either sign"},
    {"targets", "/images/*/grasps/*/waypoints/*/*_deg", kSign, "an angle, either sign"},
    {"targets", "/options/arm/**", kRemoved, "the arm's geometry: every key optional"},
    {"targets", "/options/arm/*_offset_*", kSign, "an offset of either sign"},
    {"targets", "/options/arm/j2_axis_height_mm", kSign, "a height of either sign"},
    {"targets", "/options/arm/limits_deg/*/*", kZero, "a joint limit of either sign"},
    {"targets", "/options/arm/limits_deg/j[23]/0", {M::kNegative}, "a joint limit of either sign (below max)"},
    {"train", "/*", kRemoved, "every key optional (formats.md lists the defaults)"},
    {"train", "/*/*", kRemoved, "every key optional (formats.md lists the defaults)"},
    {"train", "/augment/max_shift_px", kZero, "0: crops centred"},
    {"train", "/augment/rotate_deg", kZero, "0: no rotation"},
    {"train", "/augment/depth_noise", kZero, "0: no noise"},
    {"train", "/augment/depth_dropout", kZero, "0: no dropout"},
    {"train", "/loss/*", kZero, "a weight of 0 turns its term off"},
    {"train", "/train/weight_decay", kZero, "0: none"},
    {"train", "/train/warmup_epochs", kZero, "0: none"},
    {"train", "/train/ema", kZero, "0: off"},
    {"train", "/train/seed", {M::kZero, M::kHuge}, "a seed is any integer in [0, 2^64)"},
    {"train", "/data/synth_count", kZero, "0: no synthetic scenes"},
    {"train", "/data/synth_seed", {M::kZero, M::kHuge}, "a seed is any integer in [0, 2^64)"},
    {"train", "/data/datasets/*/kind", kRemoved, "optional: auto"},
    {"model", "/[nae]*", kRemoved, "every key optional but the format (the training config's defaults)"},
    {"model", "/*/*", kRemoved, "every key optional but the format (the training config's defaults)"},
    {"plan", "/format", kRemoved, "plans written before the version key have none"},
    {"plan", "/criterion", kAll, "words: for people"},
    {"plan", "/log_det_*", kSign, "a log-determinant of either sign"},
    {"plan", "/poses/*/log_det_after", kSign, "a log-determinant of either sign"},
    {"plan", "/min_eigenvalue_before", {M::kNegative, M::kZero, M::kHuge}, "a report: any finite value"},
    {"plan", "/poses/*/min_eigenvalue_after", {M::kNegative, M::kZero, M::kHuge}, "a report: any finite value"},
    {"plan", "/poses/*/joints_deg/*", kSign, "a joint angle, either sign"},
    {"plan", "/poses/*/dobot/*", kSign, "a position or angle, either sign"},
    {"scene", "/seed", {M::kRemoved, M::kZero, M::kHuge}, "optional; a seed is any integer in [0, 2^64)"},
    {"scene", "/camera_from_table", kAll, "derived: the inverse of table_from_camera, not read"},
    {"scene", "/camera_from_table/**", kAll, "derived: the inverse of table_from_camera, not read"},
    {"scene", "/light_dir_in_table", kRemoved, "optional: straight above"},
    {"scene", "/light_dir_in_table/*", kSign, "a direction of any sign"},
    {"scene", "/objects/*/albedo_rgb", kRemoved, "optional: grey"},
    {"scene", "/objects/*/albedo_rgb/*", kZero, "0: black"},
    {"scene", "/objects/*/*/*/center_*/*", kSign, "a position in the table frame, either sign"},
    {"scene", "/objects/*/*/*/closing_axis/*", kSign, "a direction of any sign"},
    {"scene", "/table_from_camera/[0-2]/3", kSign, "a translation of either sign"},
    {"scene", "/objects/*/primitives/*/table_from_primitive/[0-2]/3", kSign, "a translation of either sign"},
};

std::vector<Allowed> Expanded() {
  std::vector<Allowed> out;
  for (const Allowed& a : kTable) {
    if (std::string(a.reader) != "rec+cal") {
      out.push_back(a);
      continue;
    }
    for (const char* r : {"recording", "calibration"}) out.push_back({r, a.pointer, a.mutations, a.why});
  }
  return out;
}
const std::vector<Allowed> kAllowed = Expanded();

bool Matches(const std::vector<std::string>& pat, size_t i, const std::vector<std::string>& ptr, size_t k) {
  if (i == pat.size()) return k == ptr.size();
  if (pat[i] == "**") return k < ptr.size();
  if (k == ptr.size()) return false;
  return fnmatch(pat[i].c_str(), ptr[k].c_str(), 0) == 0 && Matches(pat, i + 1, ptr, k + 1);
}

std::vector<std::string> Segments(const std::string& pointer) {
  std::vector<std::string> out;
  std::string cur;
  for (size_t i = 1; i <= pointer.size(); ++i) {
    if (i == pointer.size() || pointer[i] == '/') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += pointer[i];
    }
  }
  return out;
}

// The index of the table entry allowing `m` at `pointer` of `reader`, or -1.
int AllowedBy(const std::string& reader, const std::string& pointer, M m) {
  for (size_t i = 0; i < kAllowed.size(); ++i) {
    const Allowed& a = kAllowed[i];
    if (a.reader != reader) continue;
    if (!a.mutations.count(m)) continue;
    if (Matches(Segments(a.pointer), 0, Segments(pointer), 0)) return static_cast<int>(i);
  }
  return -1;
}

// Every value's pointer below the root (containers included).
void Walk(const json& j, const std::string& at, std::vector<std::string>* out) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) {
      const std::string p = at + "/" + it.key();
      out->push_back(p);
      Walk(it.value(), p, out);
    }
  } else if (j.is_array()) {
    for (size_t i = 0; i < j.size(); ++i) {
      const std::string p = at + "/" + std::to_string(i);
      out->push_back(p);
      Walk(j[i], p, out);
    }
  }
}

// The mutations that apply to a value (a type it does not have; the number edges for numbers).
std::vector<M> MutationsOf(const json& v, bool in_object) {
  std::vector<M> out;
  if (!v.is_string()) out.push_back(M::kString);
  if (!v.is_number()) out.push_back(M::kNumber);
  if (!v.is_object()) out.push_back(M::kObject);
  if (!v.is_array()) out.push_back(M::kArray);
  if (!v.is_boolean()) out.push_back(M::kBool);
  if (!v.is_null()) out.push_back(M::kNull);
  if (in_object) out.push_back(M::kRemoved);
  if (v.is_number()) {
    for (M m : {M::kInf, M::kNegInf, M::kNaN, M::kHuge}) out.push_back(m);
    if (v.get<double>() != 0) out.push_back(M::kZero);
    out.push_back(M::kNegative);
  }
  return out;
}

const char* const kSentinel = "@@EDGE@@";

// The seed's text with the value at `pointer` mutated.
std::string Mutated(const json& seed, const std::string& pointer, M m) {
  json doc = seed;
  const json::json_pointer ptr(pointer);
  json& v = doc[ptr];
  std::string literal;
  switch (m) {
    case M::kString:
      v = "abc";
      break;
    case M::kNumber:
      v = 7;
      break;
    case M::kObject:
      v = json::object({{"a", 1}});
      break;
    case M::kArray:
      v = json::array({1});
      break;
    case M::kBool:
      v = true;
      break;
    case M::kNull:
      v = nullptr;
      break;
    case M::kRemoved: {
      json& parent = doc[ptr.parent_pointer()];
      parent.erase(ptr.back());
      break;
    }
    case M::kInf:
      literal = "1e999";
      break;
    case M::kNegInf:
      literal = "-1e999";
      break;
    case M::kNaN:
      literal = "NaN";
      break;
    case M::kNegative: {
      const double x = v.get<double>();
      if (x == 0)
        v = -1;
      else if (v.is_number_integer())
        v = -v.get<int64_t>();
      else
        v = -x;
      break;
    }
    case M::kZero:
      v = 0;
      break;
    case M::kHuge:
      v = 1e10;
      break;
  }
  if (literal.empty()) return doc.dump(1);
  v = kSentinel;
  std::string text = doc.dump(1);
  const std::string quoted = std::string("\"") + kSentinel + "\"";
  text.replace(text.find(quoted), quoted.size(), literal);
  return text;
}

// The pointer a message names after "FILE: ", or "" when it names none.
std::string PointerOf(const std::string& message, const std::string& file) {
  if (message.rfind(file + ": /", 0) != 0) return "";
  const size_t from = file.size() + 2;
  const size_t end = message.find(": ", from);
  return message.substr(from, end == std::string::npos ? std::string::npos : end - from);
}

bool IsAtOrAbove(const std::string& named, const std::string& mutated) {
  return named == mutated || mutated.rfind(named + "/", 0) == 0;
}

struct Reader {
  std::string name;
  json seed;
  std::function<void(const std::filesystem::path&)> load;
};

struct Tally {
  int mutations = 0, accepted = 0, refused = 0;
};

std::vector<bool>& Used() {
  static std::vector<bool> used(kAllowed.size(), false);
  return used;
}

std::map<std::string, Tally>& Tallies() {
  static std::map<std::string, Tally> t;
  return t;
}

void Sweep(const Reader& r) {
  test::TempDir tmp;
  const std::filesystem::path file = tmp / (r.name + ".json");
  {
    std::ofstream(file) << r.seed.dump(1);
    ASSERT_NO_THROW(r.load(file)) << r.name << ": the seed itself must load";
  }
  std::vector<std::string> pointers;
  Walk(r.seed, "", &pointers);
  Tally& tally = Tallies()[r.name];
  for (const std::string& p : pointers) {
    const json::json_pointer ptr(p);
    const bool in_object = r.seed[ptr.parent_pointer()].is_object();
    for (M m : MutationsOf(r.seed[ptr], in_object)) {
      const std::string text = Mutated(r.seed, p, m);
      if (text == r.seed.dump(1)) continue;
      std::ofstream(file) << text;
      ++tally.mutations;
      const std::string what = r.name + " " + p + " " + Name(m);
      const int allowed = AllowedBy(r.name, p, m);
      try {
        r.load(file);
        if (allowed < 0) {
          ADD_FAILURE() << what << ": accepted, and no documented meaning allows it";
        } else {
          Used()[allowed] = true;
          ++tally.accepted;
        }
      } catch (const InputError& e) {
        ++tally.refused;
        const std::string msg = e.what();
        if (allowed >= 0)
          ADD_FAILURE() << what << ": refused though documented (" << kAllowed[allowed].why << "): " << msg;
        const std::string named = PointerOf(msg, file.string());
        EXPECT_TRUE(!named.empty() && IsAtOrAbove(named, p))
            << what << ": the message must start with \"" << file.string() << ": " << p
            << "\" (or an ancestor's pointer): " << msg;
      } catch (const std::exception& e) {
        ADD_FAILURE() << what << ": " << typeid(e).name() << " instead of InputError: " << e.what();
      }
    }
  }
  std::cout << "edge values: " << r.name << ": " << tally.mutations << " mutations, " << tally.accepted
            << " accepted as documented, " << tally.refused << " refused naming the value\n";
  // Every entry of this reader was needed: the table lists only what the reader does.
  for (size_t i = 0; i < kAllowed.size(); ++i)
    if (kAllowed[i].reader == r.name && !Used()[i])
      ADD_FAILURE() << "table entry never used: " << r.name << " " << kAllowed[i].pointer << " (" << kAllowed[i].why
                    << ")";
}

// ---------------------------------------------------------------------------------------------------------------
// Seeds: small valid files of each kind, written by the project's own writers where it has them.

json IntrinsicsSeed() { return ToJson(Intrinsics::RealSenseD435()); }

json CameraSeed() {
  CameraFile c;
  c.intrinsics = Intrinsics::RealSenseD435();
  c.distortion = std::array<double, 5>{0.1, -0.2, 0.001, 0.002, 0.05};
  c.depth_scale_m_per_unit = 0.001;
  c.notes["source_of_K"] = "the vendor's sheet";
  return ToJson(c);
}

json PredictionsSeed() {
  return {{"format", kPredictionsFormat},
          {"images",
           {{{"id", "pcd0100"},
             {"note", "kept"},
             {"grasps",
              {{{"x", 320.5},
                {"y", 240.5},
                {"theta", 0.5},
                {"w", 60.0},
                {"h", 20.0},
                {"score", 0.9},
                {"candidate", true}}}}},
            {{"id", "pcd0101"}, {"grasps", json::array()}}}}};
}

json RefinedSeed() {
  Grasp3DRecord ok;
  ok.feasible = ok.force_closure = true;
  Grasp3D g;
  g.center_m = {0.01, -0.02, 0.6};
  g.contact1_m = {0.025, -0.02, 0.6};
  g.contact2_m = {-0.005, -0.02, 0.6};
  g.closing_axis = {1, 0, 0};
  g.approach = {0, 0.6, 0.8};
  g.opening_mm = 30;
  g.approach_depth_mm = 15;
  g.grasp_height_mm = 20;
  ok.pose = g;
  GraspQuality q;
  q.antipodal_angle_deg = 5;
  q.edge_distance_mm = 1.5;
  q.clearance_mm = 3;
  ok.quality = q;
  json grasp0 = {{"x", 320.0}, {"y", 240.0}, {"theta", 0.3}, {"w", 50.0}, {"h", 20.0}, {"score", 0.8}};
  grasp0["input"] = {{"x", 321.0}, {"y", 241.0}, {"theta", 0.31}, {"w", 52.0}, {"h", 20.0}};
  grasp0["grasp3d"] = ToJson(ok);
  grasp0["refine_report"] = {{"refined", true}, {"cost_final", 0.1}};
  json grasp1 = {{"x", 100.0}, {"y", 120.0}, {"theta", 1.0}, {"w", 40.0}, {"h", 20.0}, {"score", 0.5}};
  grasp1["grasp3d"] = ToJson(refine::UnusableDepthRecord("no valid depth"));
  return {{"format", kPredictionsFormat}, {"images", {{{"id", "pcd0100"}, {"grasps", {grasp0, grasp1}}}}}};
}

// The refiner's keys are read typed with the predictions (detect/predictions.h).
void LoadRefined(const std::filesystem::path& path) { LoadPredictions(path); }

json SplitSeed() {
  Split s;
  s.k = 2;
  s.seed = 3;
  s.val_fraction = 0.25;
  s.folds = {{0, {"a", "b"}, {"c"}, {"d"}}, {1, {"c", "d"}, {"a"}, {"b"}}};
  return ToJson(s);
}

json EvalSeed() {
  EvalReport r;
  r.thresholds = {0.25, 0.30};
  r.split = SplitIdentity{"image", 2, 7, "f00d"};
  FoldScore a, b;
  a.fold = 0, a.n = 10, a.missing = 1, a.correct = {7, 6};
  b.fold = 1, b.n = 9, b.missing = 2, b.correct = {5, 4};
  r.folds = {a, b};
  r.Summarize();
  return ToJson(r);
}

Eigen::Isometry3d SomePose(double tx, double ty, double tz, double angle) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(tx, ty, tz);
  return t;
}

json ArmSeed() {
  kinematics::DobotGeometry g;
  g.tool_offset_x_mm = 5;
  g.tool_offset_z_mm = 10;
  g.j2_axis_height_mm = 3;
  return {{"kind", "dobot_magician"}, {"geometry", calibrate::DobotGeometryToJson(g)}};
}

json RecordingSeed() {
  calibrate::Recording r;
  r.setup = calibrate::HandEyeSetup::kEyeToHand;
  r.camera.intrinsics = Intrinsics::RealSenseD435();
  r.camera.distortion = {0.05, -0.1, 0.001, -0.002, 0.01};
  r.marker.marker_id = 3;
  r.facts.marker_z_in_flange_m = 0.012;
  calibrate::TablePlaneFact tp;
  tp.plane_in_camera = Plane{Eigen::Vector3d(0.1, -0.2, -0.97).normalized(), 0.55};
  tp.z_in_base_m = -0.05;
  r.facts.table_plane = tp;
  calibrate::TouchedPoint t;
  t.p_in_camera = {0.05, -0.03, 0.5};
  t.p_in_base = {0.2, 0.1, -0.04};
  r.facts.touched_points = {t};
  calibrate::RecordingView v0;
  v0.name = "000";
  v0.dobot = kinematics::DobotPose{200, -30, 40, 15};
  v0.base_from_flange = calibrate::BaseFromFlange(*v0.dobot);
  v0.joints = kinematics::DobotJoints{-8.5, 30, 45, 23.5};
  v0.corners = calibrate::CornerObservation{{0, 1, 15}, {{100.5, 200.5}, {120.5, 201.5}, {300.25, 410.75}}};
  calibrate::RecordingView v1;
  v1.name = "001";
  v1.base_from_flange = SomePose(0.2, 0.05, 0.1, 0.3);
  v1.image = "001.png";
  v1.depth = "001_depth.tiff";
  v1.corners = calibrate::CornerObservation{{2}, {{50.0, 60.0}}};
  r.views = {v0, v1};
  json j = ToJson(r);
  j["arm"] = ArmSeed();
  j["truth"] = {{"base_from_camera", calibrate::MatrixToJson(SomePose(0.3, 0, 0.6, 2.5))}};
  return j;
}

json CalibrationSeed() {
  calibrate::HandEyeCalibration c;
  c.base_from_camera = SomePose(0.3, 0.02, 0.6, 2.5);
  c.flange_from_marker = SomePose(0.01, -0.02, 0.012, 0.1);
  c.intrinsics = Intrinsics::RealSenseD435();
  c.distortion = {0.05, -0.1, 0.001, -0.002, 0.01};
  c.table_plane_in_base = Plane{Eigen::Vector3d(0.01, 0.02, 1).normalized(), 0.05};
  c.stddev = {{"base_from_camera.tx_m", 0.001}, {"base_from_camera.rz_deg", 0.05}};
  c.rms_px = 0.3;
  c.rms_mm = 0.4;
  calibrate::LeaveOneOut loo;
  loo.rms_px = 0.35, loo.rms_mm = 0.45;
  loo.per_view = {{"000", 0.3, 0.4}};
  c.loo = loo;
  c.observability.fixed = {"marker z on the flange = 12 mm"};
  c.observability.eigenvalues = {0.5, 120.0};
  c.observability.condition = 240;
  c.solver = {{"iterations", 12}, {"method", "bundle adjustment"}};
  json j = ToJson(c);
  j["arm"] = ArmSeed();
  return j;
}

json TargetsSeed() {
  pipeline::Targets t;
  t.calibration = "cal.json";
  t.refined = "refined.json";
  pipeline::TargetImage im;
  im.id = "pcd0100";
  im.best = 0;
  pipeline::TargetGrasp g;
  g.index = 0;
  g.rect = {320, 240, 0.3, 50, 20, 0.8};
  kinematics::GraspPlan plan;
  plan.executable = true;
  plan.center_in_base_mm = {220, -30, 10};
  plan.approach_in_base = {0, 0, -1};
  plan.closing_axis_in_base = {1, 0, 0};
  plan.approach_tilt_deg = 2;
  plan.closing_axis_tilt_deg = 1;
  plan.yaw_choices_deg[0] = 20, plan.yaw_choices_deg[1] = -160, plan.yaw_choice = 0;
  plan.max_opening_mm = 27.5, plan.object_width_mm = 15, plan.side_margin_mm = 2.25;
  plan.fingers_above_table_mm = 3;
  plan.waypoints = {{"pre_grasp", "open", {220, -30, 50, 20}, {-7.8, 20, 40, 27.8}},
                    {"grasp", "close", {220, -30, 10, 20}, {-7.8, 25, 50, 27.8}},
                    {"lift", "closed", {220, -30, 50, 20}, {-7.8, 20, 40, 27.8}}};
  g.plan = plan;
  im.grasps = {g};
  t.images = {im};
  t.summary.images = 1, t.summary.grasps = 1, t.summary.planned = 1, t.summary.images_with_a_plan = 1;
  return ToJson(t);
}

json PlanSeed() {
  json pose = {{"joints_deg", {10.0, 30.0, 40.0, -5.0}},
               {"dobot", {{"x_mm", 210.0}, {"y_mm", 37.0}, {"z_mm", 20.0}, {"r_deg", 5.0}}},
               {"log_det_after", -10.5},
               {"min_eigenvalue_after", 0.004}};
  return {{"format", "grasp-calibration-plan/1"},
          {"criterion", "D-optimal (log det of the information)"},
          {"log_det_before", -12.5},
          {"min_eigenvalue_before", 0.002},
          {"poses", json::array({pose})}};
}

json SceneSeed() {
  sim::SynthOptions opt;
  opt.min_objects = opt.max_objects = 1;
  return ToJson(sim::GenerateScene("pcd5000", 3, 0, opt));
}

TEST(EdgeValues, Intrinsics) {
  Sweep({"intrinsics", IntrinsicsSeed(), [](const auto& p) { LoadIntrinsics(p); }});
}
TEST(EdgeValues, CameraFiles) {
  Sweep({"camera", CameraSeed(), [](const auto& p) { LoadCameraFile(p); }});
}
TEST(EdgeValues, Grippers) {
  Sweep({"gripper", ToJson(GripperModel{}), [](const auto& p) { LoadGripper(p); }});
}
TEST(EdgeValues, Predictions) {
  Sweep({"predictions", PredictionsSeed(), [](const auto& p) { LoadPredictions(p); }});
}
TEST(EdgeValues, RefinedGrasps) { Sweep({"refined", RefinedSeed(), LoadRefined}); }
TEST(EdgeValues, Splits) {
  Sweep({"split", SplitSeed(), [](const auto& p) { LoadSplit(p); }});
}
TEST(EdgeValues, EvaluationReports) {
  Sweep({"eval", EvalSeed(), [](const auto& p) { LoadEvalReport(p); }});
}
TEST(EdgeValues, Recordings) {
  Sweep({"recording", RecordingSeed(), [](const auto& p) { calibrate::LoadRecording(p); }});
}
TEST(EdgeValues, Calibrations) {
  Sweep({"calibration", CalibrationSeed(), [](const auto& p) { calibrate::LoadCalibration(p); }});
}
TEST(EdgeValues, Targets) {
  Sweep({"targets", TargetsSeed(), [](const auto& p) { pipeline::LoadTargets(p); }});
}
TEST(EdgeValues, CalibrationPlans) {
  Sweep({"plan", PlanSeed(), [](const auto& p) { calibrate::CalibrationPlanFromJson(ReadJsonFile(p), p.string()); }});
}
TEST(EdgeValues, SyntheticScenes) {
  Sweep({"scene", SceneSeed(), [](const auto& p) { sim::SynthSceneFromJson(ReadJsonFile(p), p.string()); }});
}
#ifdef GRASP_EDGE_WITH_NET
TEST(EdgeValues, TrainingConfigs) {
  net::TrainConfig c;
  c.train.init = "start.pt";
  c.train.ema = 0.99;
  c.train.seed = 5;
  c.augment.depth_dropout = 0.1;
  c.synth_count = 10;
  c.datasets = {{"../cornell", DatasetKind::kCornell}};
  Sweep({"train", ToJson(c), [](const auto& p) { net::LoadTrainConfig(p); }});
}
TEST(EdgeValues, ModelDescriptions) {
  Sweep(
      {"model", ToJson(net::ModelMeta{}), [](const auto& p) { net::ModelMetaFromJson(ReadJsonFile(p), p.string()); }});
}
#endif

// ---------------------------------------------------------------------------------------------------------------
// Text readers: each number of each line replaced; a bad line is skipped with a warning naming FILE:LINE
// (Cornell, Jacquard: their documented leniency, datasets hold a few broken lines) or refused with an InputError
// "FILE:LINE: ..." (the supplement, whose files are generated).

struct TextReader {
  std::string name;
  std::vector<std::string> lines;
  char sep;
  bool strict;  // InputError; else a warning and the rectangle skipped
  std::function<RectFileResult(const std::filesystem::path&)> read;
  // Replacements of token `k` that the format gives a meaning to.
  std::function<bool(size_t k, const std::string& value)> allowed;
};

std::vector<std::string> SplitLine(const std::string& line, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

void SweepText(const TextReader& r) {
  test::TempDir tmp;
  const std::filesystem::path file = tmp / (r.name + ".txt");
  const auto write = [&](const std::vector<std::string>& lines) {
    std::ofstream out(file);
    for (const auto& l : lines) out << l << "\n";
  };
  write(r.lines);
  const RectFileResult base = r.read(file);
  ASSERT_TRUE(base.warnings.empty()) << r.name << ": the seed must read cleanly";
  int mutations = 0, accepted = 0, refused = 0;
  for (size_t i = 0; i < r.lines.size(); ++i) {
    const std::vector<std::string> tok = SplitLine(r.lines[i], r.sep);
    for (size_t k = 0; k <= tok.size(); ++k) {
      std::vector<std::string> values = {"nan", "inf", "-inf", "0", "1e10", "abc"};
      if (k < tok.size()) values.push_back(tok[k][0] == '-' ? tok[k].substr(1) : "-" + tok[k]);
      if (k == tok.size()) values = {"removed"};
      for (const std::string& v : values) {
        std::vector<std::string> t = tok;
        if (k == tok.size())
          t.pop_back();  // the last number missing
        else
          t[k] = v;
        if (t == tok) continue;
        std::string line;
        for (size_t x = 0; x < t.size(); ++x) line += (x ? std::string(1, r.sep) : "") + t[x];
        std::vector<std::string> lines = r.lines;
        lines[i] = line;
        write(lines);
        ++mutations;
        const std::string what = r.name + " line " + std::to_string(i + 1) + " token " + std::to_string(k) + " = " + v;
        const std::string at = file.string() + ":" + std::to_string(i + 1) + ":";
        const bool ok = k < tok.size() && r.allowed(k, v);
        try {
          const RectFileResult res = r.read(file);
          if (ok) {
            EXPECT_TRUE(res.warnings.empty()) << what << ": documented, yet warned";
            ++accepted;
            continue;
          }
          ASSERT_FALSE(r.strict) << what << ": accepted";
          const bool named = std::any_of(res.warnings.begin(), res.warnings.end(),
                                         [&](const Warning& w) { return w.ToString().rfind(at, 0) == 0; });
          EXPECT_TRUE(named && res.skipped > 0) << what << ": no warning naming " << at;
          ++refused;
        } catch (const InputError& e) {
          EXPECT_TRUE(r.strict) << what << ": " << e.what();
          EXPECT_FALSE(ok) << what << ": documented, yet refused: " << e.what();
          EXPECT_EQ(std::string(e.what()).rfind(at, 0), 0u) << what << ": " << e.what();
          ++refused;
        } catch (const std::exception& e) {
          ADD_FAILURE() << what << ": " << e.what();
        }
      }
    }
  }
  std::cout << "edge values: " << r.name << ": " << mutations << " mutations, " << accepted
            << " accepted as documented, " << refused << " refused naming the line\n";
  Tallies()[r.name] = {mutations, accepted, refused};
}

bool IsPlainNumber(const std::string& v) {
  return v != "nan" && v != "inf" && v != "-inf" && v != "abc" && v != "1e10";
}

TEST(EdgeValues, CornellRectangles) {
  // Pixel coordinates: 0 and negative ones (a corner past the image's edge) are coordinates like any other.
  SweepText({"cornell",
             {"253.0 319.7", "309.0 324.0", "307.0 350.0", "251.0 345.7"},
             ' ',
             false,
             ReadCornellRectFile,
             [](size_t, const std::string& v) { return IsPlainNumber(v); }});
}

TEST(EdgeValues, JacquardLines) {
  // x, y: a centre may lie past the edge; theta any angle; w and h must be positive.
  SweepText({"jacquard",
             {"512.0;480.5;-30.0;60.0;20.0", "100.0;120.0;45.0;40.0;15.0"},
             ';',
             false,
             ReadJacquardGraspFile,
             [](size_t k, const std::string& v) { return k < 3 && IsPlainNumber(v); }});
}

TEST(EdgeValues, SupplementAnnotations) {
  // cls 1..19; x_min < x_max, y_min < y_max; a box may start at 0 or before the edge.
  SweepText({"supplement",
             {"5 10 20 60 45", "12 100.5 80 150 140"},
             ' ',
             true,
             ReadSupplementAnnotationFile,
             [](size_t k, const std::string& v) { return (k == 1 || k == 2) && IsPlainNumber(v); }});
}

}  // namespace
}  // namespace grasp
