// Executing one planned grasp of a targets file (`grasp-targets/1`, written by `grasp plan`) on a Dobot Magician:
// re-checking every waypoint before anything is sent, then pre-grasp -> open -> grasp -> close -> lift, each queued
// command waited for by its queue index with a timeout and each waypoint's pose read back and compared with its
// target. Any mismatch, alarm, timeout, lost link or cancellation force-stops the queue and is reported with the
// step and the cause.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <grasp/arm/dobot_client.h>
#include <grasp/kinematics/dobot_kinematics.h>
#include <grasp/pipeline/targets.h>
#include <grasp/pipeline/targets_io.h>

namespace grasp::arm {

// The targets file as execution reads it (pipeline/targets.h, the one reader of the format).
using Waypoint = kinematics::Waypoint;
using Workspace = kinematics::Workspace;
using pipeline::LoadTargets;
using pipeline::PlannedGrasp;
using pipeline::TargetsFile;

// The grasp to execute: with no image, the first planned grasp of the first image that has one; with an image,
// its `rank`-th planned grasp (0 = the best). Throws InputError saying what is missing.
PlannedGrasp SelectGrasp(const TargetsFile& t, const std::optional<std::string>& image, int rank = 0);

// Every problem of a grasp's waypoints, each naming the waypoint: joint limits, joints that do not give the
// stated pose (more than 0.5 mm), the workspace, the table (fingers above it by at least the clearance), the
// order (pre-grasp and lift above the grasp). Empty when the grasp may be executed.
std::vector<std::string> CheckWaypoints(const PlannedGrasp& g, const TargetsFile& t);

struct ExecuteOptions {
  double speed_pct = 30;      // velocity and acceleration ratio of every move
  double tolerance_mm = 0.5;  // read-back pose against the target
  double move_timeout_s = 30;
  double gripper_timeout_s = 5;
  bool home = false;                                // home the arm first (SetHOMECmd)
  bool clear_alarms = false;                        // clear alarms present before starting (else they stop the run)
  std::function<bool()> cancelled;                  // asked while waiting (Ctrl-C)
  std::function<void(const std::string&)> on_step;  // progress lines
};

struct WaypointResult {
  std::string name;
  kinematics::DobotPose target;
  Pose reported;
  double error_mm = 0;
};

struct ExecuteResult {
  bool ok = false;
  std::string failed_step;  // "pre_grasp", "close gripper", "start", ...
  std::string cause;
  bool queue_stopped = false;  // the force stop was sent and answered after the failure
  std::vector<WaypointResult> reached;
};

ExecuteResult Execute(DobotClient& arm, const PlannedGrasp& g, const ExecuteOptions& opt);

struct SimArmOptions;
// Executes g on a simulated arm served for the run on a pseudo-terminal at `link` (sim_arm.h), the packets logged
// to log_path. The server is stopped before it returns.
ExecuteResult ExecuteOnSimulatedArm(const PlannedGrasp& g, const std::string& link, const std::string& log_path,
                                    const SimArmOptions& sim, const ExecuteOptions& opt = {});

}  // namespace grasp::arm
