// The state file of a simulated arm (sim_arm_io.h): where the arm really is, and whether it is moving.
#include <grasp/arm/sim_arm_io.h>

#include <array>

#include <nlohmann/json.hpp>

namespace grasp::arm {

std::string SimArmStateText(const SimArm& arm) {
  const Pose t = arm.TruePose();
  const std::array<double, 4> j = arm.TrueJointsDeg();
  const nlohmann::json state = {{"moving", arm.moving()},
                                {"last_finished_index", arm.last_finished_index()},
                                {"true_pose", {t.x, t.y, t.z, t.r}},
                                {"true_joints_deg", {j[0], j[1], j[2], j[3]}}};
  return state.dump() + "\n";
}

}  // namespace grasp::arm
