// An internal header of sim_arm_link.cc, not meant for users (ServeSimArm, sim_arm.h, writes the file): the JSON of
// a simulated arm's true state, the state file LINK.state.json that a simulated camera renders from, made in
// sim_arm_io.cc.
#pragma once

#include <string>

#include <grasp/arm/sim_arm.h>

namespace grasp::arm {

// {"moving", "last_finished_index", "true_pose": [x, y, z, r], "true_joints_deg": [j1, j2, j3, j4]} and "\n".
std::string SimArmStateText(const SimArm& arm);

}  // namespace grasp::arm
