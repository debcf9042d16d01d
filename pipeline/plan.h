// Planning refined grasps for the Dobot Magician through an eye-to-hand calibration: the refined grasp as the
// planner's camera-frame grasp, the plan options a calibration implies, and the planning loop over a refined-grasps
// file that gives the targets (targets.h).
#pragma once

#include <cmath>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/kinematics/grasp_to_joints.h>
#include <grasp/detect/predictions.h>
#include <grasp/pipeline/targets.h>
#include <grasp/detect/grasp_record.h>
#include <grasp/sim/synth.h>

namespace grasp::pipeline {

// The refiner's 3-D grasp as the planner's grasp: centre, closing axis, approach and opening as they are, and the
// refiner's table, grasp_height_mm below the grasp point along the approach (its table normal), when that height is
// known (finite).
kinematics::GraspPoseInCamera ToCameraGrasp(const Grasp3D& g);

// The arm's geometry and the table plane from the calibration where it has them, the rest the defaults.
kinematics::PlanOptions PlanOptionsFor(const calibrate::HandEyeCalibration& cal);

// Where a calibrated camera sits over the arm's table (table frame: z up, surface z = 0): the calibration's table
// plane, else the plane z = table_z_mm of the base frame. For synthetic scenes seen by that camera. Throws
// InputError unless the calibration is eye-to-hand.
Eigen::Isometry3d TableFromCamera(const calibrate::HandEyeCalibration& cal, double table_z_mm);

// Synthetic scenes seen by the camera of the eye-to-hand calibration in file `calibration` (its intrinsics, and
// TableFromCamera's pose); the rest of `o` as it is.
void SeeFromCalibration(const std::filesystem::path& calibration, double table_z_mm, sim::SynthOptions* o);

// Synthetic scenes as the calibrated camera sees them over the arm's table (TableFromCamera); with `arm_reach`,
// objects only where the arm works (an annulus of 170-290 mm about its base axis) and only graspable ones.
sim::SynthOptions SceneOptionsForCalibratedCamera(const calibrate::HandEyeCalibration& cal, double table_z_mm,
                                                  bool arm_reach);

// Plans every grasp of every image of a refined-grasps file (detect/predictions.h, with grasp3d): a grasp is rejected, with its
// reasons, when it was not refined, the refiner found it infeasible or (require_force_closure) not in force closure,
// it was refined on approximate geometry, or the planner rejects it. `where` names the input in errors (a malformed
// grasp3d: where: images[0].grasps[1].grasp3d.center_m). Throws InputError unless the calibration is eye-to-hand.
Targets PlanTargets(const Predictions& refined, const calibrate::HandEyeCalibration& cal,
                    const kinematics::PlanOptions& opt, bool require_force_closure, const std::string& where);

// The gripper to plan `refined` for: the one its grasps were refined for when the file records it (grasp refine
// writes it), else `given` (--gripper), else the default (the Dobot Magician's kit). Throws InputError naming both
// files and the dimensions that differ when `given` is not the recorded one: a plan for another gripper than the
// refinement's would check the opening and the clearance against the wrong jaws.
GripperModel GripperForPlan(const Predictions& refined, const std::optional<GripperModel>& given,
                            const std::string& refined_where, const std::string& given_where);

// `grasp plan`'s request (its options by the same names): the files, the planner's limits, and overrides of what the
// calibration gives (NaN: the calibration's, else the default).
struct PlanRequest {
  std::string calibration, in, out;  // the eye-to-hand calibration, the refined grasps, the targets to write
  std::string gripper;               // gripper JSON (empty: the refinement's, else the default; GripperForPlan)
  double max_approach_tilt_deg = 10, max_closing_tilt_deg = 10, pre_mm = 40, lift_mm = 40, table_clearance_mm = 1;
  double table_z_mm = NAN, tool_x = NAN, tool_y = NAN, tool_z = NAN, closing_angle_deg = 0;
  bool allow_no_force_closure = false;
};

// PlanFiles' work on inputs already read: the request's limits and overrides, `given` the gripper it names (read),
// request.in and request.calibration only naming the inputs (in errors and in the targets' "refined" and
// "calibration"); nothing is written.
Targets PlanLoaded(const Predictions& refined, const calibrate::HandEyeCalibration& cal, const PlanRequest& request,
                   const std::optional<GripperModel>& given);

// Runs the request: loads the calibration and the refined grasps, plans them (PlanTargets, the gripper as
// GripperForPlan chooses) and writes the targets to request.out atomically; returns them. Throws InputError for
// files that cannot be read or do not fit together, OutputError when the targets cannot be written.
Targets PlanFiles(const PlanRequest& request);

// What an arm should try first: in each image, the grasps the refiner found in force closure ahead of the rest,
// the order kept within each group.
void RankForceClosureFirst(Predictions* refined);

}  // namespace grasp::pipeline
