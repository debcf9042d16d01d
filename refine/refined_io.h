// The refined-grasps file: the predictions format (detect/predictions.h) with, on every grasp, what `grasp refine`
// found: "grasp3d" (the 3-D grasp, its quality and verdict), "refine_report" (the solver's report) and "input" (the
// rectangle before refinement). The stages after refinement (ranking, planning) read grasp3d through the typed
// Grasp3DRecord below, never field by field.
//
//   "grasp3d": {"center_m": [x, y, z], "contacts_m": [[..], [..]], "closing_axis": [..], "approach": [..],
//               "opening_mm", "approach_depth_mm", "grasp_height_mm",
//               "quality": {"antipodal_angle_deg", "edge_distance_mm", "clearance_mm"},
//               "force_closure", "feasible", "approximate", "infeasible_reason" (when not feasible)}
//   or, for an image whose depth was unusable, {"feasible": false, "force_closure": false, "infeasible_reason"}.
#pragma once

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>

#include <grasp/detect/predictions.h>
#include <grasp/refine/refiner.h>

namespace grasp::refine {

// One grasp's "grasp3d" record.
struct Grasp3DRecord {
  bool feasible = false;
  bool force_closure = false;
  bool approximate = false;       // refined on approximate geometry (range depth without its own intrinsics)
  std::string infeasible_reason;  // when not feasible
  // The 3-D grasp (camera frame) and its quality; absent when the depth was unusable. A file without
  // grasp_height_mm reads it as NaN (its table is then unknown).
  std::optional<Grasp3D> pose;
  std::optional<GraspQuality> quality;  // written with the pose; a reader takes what is there
};

// The record of a refinement (approximate: the scene's geometry was approximate).
Grasp3DRecord RecordOf(const RefinedGrasp& g, bool approximate);
// The record of a grasp that could not be refined because its image's depth was unusable (`why`).
Grasp3DRecord UnusableDepthRecord(const std::string& why);

nlohmann::json ToJson(const Grasp3DRecord& r);
// Reads a grasp3d object. Flags absent read as false; the pose is read when "center_m" is present, and then
// center_m (z > 0), closing_axis and approach (unit vectors) and opening_mm (positive) are required; grasp_height_mm
// (NaN when absent), approach_depth_mm (0), contacts_m (the centre) and quality (absent) are optional. A record
// without center_m holds only the flags and the reason, and is not feasible. Unknown keys are refused. Throws
// InputError naming the source and the value's pointer ("r.json: /images/0/grasps/2/grasp3d/center_m/1: must be a
// number, got an object").
Grasp3DRecord Grasp3DFromJson(const JsonIn& j);
Grasp3DRecord Grasp3DFromJson(const nlohmann::json& j, const JsonPlace& where);
// The grasp3d record of a grasp of a refined-grasps file (`grasp` is the grasp's place: FILE, /images/i/grasps/k);
// nullopt when it has none (not refined).
std::optional<Grasp3DRecord> ReadGrasp3D(const PredictedGrasp& g, const JsonPlace& grasp);

nlohmann::json ToJson(const RefineReport& r);

// Writes a refinement into a grasp of a predictions file: its rectangle becomes the refined one (keeping the input's
// score) and "input", "grasp3d" and "refine_report" are set.
void StoreRefinement(const RefinedGrasp& r, bool approximate, PredictedGrasp* g);

}  // namespace grasp::refine
