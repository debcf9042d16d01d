// `grasp demo --execute-sim`: the first planned grasp of a targets file executed on a simulated Dobot Magician
// served on a pseudo-terminal in this process (time x10), through the same driver and checks as `grasp execute`
// (execute.h), with the poses the arm reports reached.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <grasp/arm/execute.h>

namespace grasp::arm {

// Executes the first planned grasp of the targets file `targets` on a simulated arm linked at out/sim_arm.pty, the
// packets logged to out/execute_sim.jsonl; each line of the report (indented for the demo's, no newline) goes to
// `report`: the grasp, each waypoint reached (pose and distance from its target), done. A file with no planned
// grasp is reported ("nothing to execute") and returns nullopt. Throws InputError when a waypoint fails its checks
// (nothing is sent), std::runtime_error when the execution stops (after the waypoints reached were reported).
std::optional<ExecuteResult> ExecuteFirstGraspSimulated(const std::filesystem::path& targets,
                                                        const std::filesystem::path& out,
                                                        const std::function<void(const std::string&)>& report);

}  // namespace grasp::arm
