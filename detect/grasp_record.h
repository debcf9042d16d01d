// What refinement says about a grasp, in the terms of every stage after it (ranking, planning, the predictions
// format's "grasp3d" and "refine_report", predictions.h): plain values, no solver. The refiner (refine/refiner.h)
// produces them; these are their definitions, so that a predictions file carries them typed.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace grasp {

struct ResidualShare {
  std::string name;  // "edge", "antipodal", "clearance", "prior"
  double cost = 0;
};

struct RefineReport {
  bool refined = false;    // the refined grasp replaced the input (it ends in force closure); when false the
                           // input is returned as it stands, measured, with its verdict
  bool converged = false;  // Ceres reached a convergence criterion
  bool feasible = false;   // the object fits the gripper along the final closing axis
  std::string infeasible_reason;
  double cost_initial = 0;  // total cost at the input
  double cost_global = 0;   // after the global step
  double cost_final = 0;    // after the local solve
  int iterations = 0;       // Ceres iterations
  int global_evaluations = 0;
  int restarts = 0;                   // local solves started again from other points of the global step (RefineOptions)
  std::vector<ResidualShare> shares;  // at the solution, largest first
  std::string dominant;               // name of the largest share
  bool centred_along_face = false;    // moved to the middle of its face's force-closure stretch (see RefineOptions)
  bool grasp_set = false;             // taken from its object's grasp set (refine/grasp_set.h), then polished
  double seconds = 0;
};

struct Grasp3D {
  Eigen::Vector3d center_m, contact1_m, contact2_m;  // camera frame (OpenCV), metres
  Eigen::Vector3d closing_axis, approach;            // unit vectors, camera frame; approach points into the table
  double opening_mm = 0;                             // contact separation: what the jaws close to
  double approach_depth_mm = 0;                      // how far below the object's top the fingers close
  double grasp_height_mm = 0;                        // closing height above the table
};

struct GraspQuality {
  double antipodal_angle_deg = 0;  // the larger angle between a contact normal and the closing axis
  double edge_distance_mm = 0;     // the larger |sdf| at the contacts
  double clearance_mm = 0;         // the smallest free margin below the fingers' path (negative: a collision)
  bool force_closure = false;      // both contacts inside the friction cone, fingers free, object fits
};

// One grasp's "grasp3d" record: the refiner's verdict and, when the depth was usable, the 3-D grasp.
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

}  // namespace grasp
