// The targets format (`grasp-targets/1`), what `grasp plan` writes and `grasp execute` reads:
//   {"format": "grasp-targets/1", "calibration": path, "refined": path,
//    "frame": words on the units,
//    "options": {the checks' thresholds, the table's source, the gripper, the workspace, the arm},
//    "images": [{"id", "best": index of the first planned grasp or null,
//                "grasps": [{"index" (rank in the refined file), "status": "planned" | "rejected",
//                            "reasons": [{"code", "message"}] (empty when planned),
//                            "rect": {x, y, theta, w, h, score},
//                            "in_base": {"center_mm", "approach", "closing_axis", "approach_tilt_deg",
//                                        "closing_axis_tilt_deg"} (absent when the refiner gave no 3-D grasp),
//                            "tool_r_choices_deg": [r, r + 180], "tool_r_deg": the chosen one or null,
//                            "gripper": {"max_opening_mm", "object_width_mm", "side_margin_mm", "command"},
//                            "fingers_above_table_mm": number or null,
//                            "waypoints": [{"name", "gripper", "x_mm", "y_mm", "z_mm", "r_deg",
//                                           "j1_deg", "j2_deg", "j3_deg", "j4_deg"}] (pre_grasp, grasp, lift)}]}],
//    "summary": {"images", "grasps", "planned", "rejected", "images_with_a_plan", "rejections": {code: count}}}
// Files written before the key was renamed carry the version as "schema"; the reader accepts both.
// The values here (one type, Targets, written and read back); targets_io.h writes and reads the file.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <grasp/kinematics/grasp_to_joints.h>
#include <grasp/detect/grasp_rect.h>

namespace grasp::pipeline {

inline constexpr const char* kTargetsFormat = "grasp-targets/1";

enum class TargetStatus { kPlanned, kRejected };
std::string ToString(TargetStatus s);  // "planned", "rejected"

// One grasp of the refined file, planned or rejected with its reasons.
struct TargetGrasp {
  int index = 0;  // its rank in the refined file
  GraspRect rect;
  std::optional<kinematics::GraspPlan> plan;   // absent when the refiner gave no 3-D grasp
  std::vector<kinematics::Rejection> reasons;  // the refiner's and the planner's; empty when planned
  TargetStatus status() const { return reasons.empty() ? TargetStatus::kPlanned : TargetStatus::kRejected; }
};

struct TargetImage {
  std::string id;
  std::optional<size_t> best;  // index of the first planned grasp
  std::vector<TargetGrasp> grasps;
};

struct TargetsSummary {
  size_t images = 0;
  int grasps = 0, planned = 0, images_with_a_plan = 0;
  std::map<std::string, int> rejections;  // code -> count
};

// A targets file: what `grasp plan` writes and what `grasp execute` reads back (targets_io.h). Of a grasp's plan the
// file holds its geometry, its yaw choice, the gripper's margins, the fingers' height above the table and, when the
// grasp is planned, its waypoints; read back, the plan is `executable` when the grasp is planned and its own
// `rejections` are empty (the grasp's `reasons` hold them).
struct Targets {
  std::string path;         // the file it was read from (empty for targets planned in memory); not written
  std::string calibration;  // where the calibration and the refined grasps came from (written when not empty)
  std::string refined;
  kinematics::PlanOptions options;  // the planner's; execution checks with arm, workspace and table_clearance_mm
  bool require_force_closure = true;
  std::vector<TargetImage> images;
  TargetsSummary summary;
};

// The counts of `images` (what Targets::summary holds; the reader recomputes them from the grasps).
TargetsSummary Summarize(const std::vector<TargetImage>& images);

// A few lines for a person: the counts, then each image's best grasp (at most max_images images).
std::string FormatPlanSummary(const Targets& t, size_t max_images);

// What executing a planned grasp needs: its waypoints and the fingers' height above the table, with where it came
// from (a view of one TargetGrasp of a Targets).
struct PlannedGrasp {
  std::string image_id;
  int index = -1;  // the grasp's index in its image (rank in the refined file)
  std::vector<kinematics::Waypoint> waypoints;
  std::optional<double> fingers_above_table_mm;
};

// The planned grasps of an image in rank order, as execution takes them (a planned grasp without a plan has no
// waypoints and no height above the table).
std::vector<PlannedGrasp> PlannedGrasps(const TargetImage& im);

}  // namespace grasp::pipeline
