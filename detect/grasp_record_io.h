// The JSON of grasp_record.h's values, as the predictions format holds them on a grasp (predictions.h):
//   "grasp3d": {"center_m": [x, y, z], "contacts_m": [[..], [..]], "closing_axis": [..], "approach": [..],
//               "opening_mm", "approach_depth_mm", "grasp_height_mm",
//               "quality": {"antipodal_angle_deg", "edge_distance_mm", "clearance_mm"},
//               "force_closure", "feasible", "approximate", "infeasible_reason" (when not feasible)}
//   or, for an image whose depth was unusable, {"feasible": false, "force_closure": false, "infeasible_reason"};
//   "refine_report": {"refined", "converged", "cost_initial", "cost_global", "cost_final", "iterations",
//                     "global_evaluations", "restarts", "centred_along_face", "grasp_set", "dominant", "costs": {name: cost},
//                     "ms"} (the report's feasible and infeasible_reason are grasp3d's).
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>
#include <grasp/detect/grasp_record.h>

namespace grasp {

nlohmann::json ToJson(const Grasp3DRecord& r);
// Reads a grasp3d object. Flags absent read as false; the pose is read when "center_m" is present, and then
// center_m (z > 0), closing_axis and approach (unit vectors) and opening_mm (positive) are required; grasp_height_mm
// (NaN when absent), approach_depth_mm (0), contacts_m (the centre) and quality (absent) are optional. A record
// without center_m holds only the flags and the reason, and is not feasible. Unknown keys are refused. Throws
// InputError naming the source and the value's pointer ("r.json: /images/0/grasps/2/grasp3d/center_m/1: must be a
// number, got an object").
Grasp3DRecord Grasp3DFromJson(const JsonIn& j);
Grasp3DRecord Grasp3DFromJson(const nlohmann::json& j, const JsonPlace& where);

nlohmann::json ToJson(const RefineReport& r);
// Every member optional (its default when absent), each checked; unknown keys refused. The shares come back in
// the order of their names (the JSON object's).
RefineReport RefineReportFromJson(const JsonIn& j);

}  // namespace grasp
