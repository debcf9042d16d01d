// grasp plan: refined 3-D grasps (camera frame) -> Dobot Magician joint targets through an eye-to-hand calibration.
// Option parsing and printing; the work is pipeline/plan.h (PlanFiles), the targets format pipeline/targets.h.
#include <iostream>

#include "apps/app_util.h"
#include <grasp/pipeline/plan.h>

namespace grasp::app {

void AddPlan(CLI::App& app, std::vector<Command>& cmds) {
  auto o = std::make_shared<pipeline::PlanRequest>();
  CLI::App* sub = app.add_subcommand(
      "plan",
      "Map refined 3-D grasps into the Dobot Magician's base frame and write joint targets (pre-grasp, grasp, "
      "lift) for those a 4-axis arm can execute; the others with their reasons");
  sub->add_option("--calibration", o->calibration, "Eye-to-hand calibration (grasp-calibration/1)")->required();
  sub->add_option("--in", o->in, "Refined grasps (grasp refine's output, with grasp3d)")->required();
  sub->add_option("--out", o->out, "Joint targets to write (grasp-targets/1)")->required();
  sub->add_option("--gripper", o->gripper,
                  "Gripper geometry JSON (default: the one the grasps were refined for, else the Dobot Magician "
                  "gripper kit; another than the refinement's is refused)");
  RealOption(sub->add_option("--max-approach-tilt-deg", o->max_approach_tilt_deg,
                             "Largest angle of the approach from vertical"),
             {0, 90, false, true});
  RealOption(sub->add_option("--max-closing-tilt-deg", o->max_closing_tilt_deg,
                             "Largest angle of the closing axis from horizontal"),
             {0, 90, false, true});
  RealOption(sub->add_option("--pre-grasp-mm", o->pre_mm, "Pre-grasp height above the grasp point"),
             NumberRange::NonNegative(1000));
  RealOption(sub->add_option("--lift-mm", o->lift_mm, "Lift height above the grasp point"),
             NumberRange::NonNegative(1000));
  RealOption(sub->add_option("--table-clearance-mm", o->table_clearance_mm,
                             "Fingers' lowest corner at least this above the table"),
             NumberRange::NonNegative(1000));
  RealOption(
      sub->add_option("--table-z-mm", o->table_z_mm,
                      "The table as the plane z = this in the base frame (default: the calibration's table plane, else "
                      "the table each grasp was measured on)"),
      NumberRange::Any(1e4));
  RealOption(
      sub->add_option("--tool-offset-x-mm", o->tool_x, "Tool point (between the fingertips) in the flange frame, x"),
      NumberRange::Any(1000));
  RealOption(sub->add_option("--tool-offset-y-mm", o->tool_y, "... y"), NumberRange::Any(1000));
  RealOption(sub->add_option("--tool-offset-z-mm", o->tool_z, "... z (positive: lower)"), NumberRange::Any(1000));
  RealOption(sub->add_option("--gripper-closing-angle-deg", o->closing_angle_deg,
                             "Angle of the jaws' closing axis from the tool's x axis"),
             NumberRange::Closed(-360, 360));
  sub->add_flag("--allow-no-force-closure", o->allow_no_force_closure,
                "Also plan grasps the refiner found feasible but not in force closure");
  cmds.push_back({sub, [o]() {
                    const pipeline::Targets t = pipeline::PlanFiles(*o);
                    std::cout << pipeline::FormatPlanSummary(t, 20) << "-> " << o->out << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
