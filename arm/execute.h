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
#include <grasp/core/io_util.h>
#include <grasp/kinematics/dobot_kinematics.h>
#include <grasp/pipeline/targets.h>
#include <grasp/pipeline/targets_io.h>

namespace grasp::arm {

// The targets as `grasp plan` writes them and execution reads them back (pipeline/targets.h, one type both ways);
// a PlannedGrasp is the view of one planned grasp that execution consumes.
using Waypoint = kinematics::Waypoint;
using Workspace = kinematics::Workspace;
using pipeline::LoadTargets;
using pipeline::PlannedGrasp;
using pipeline::Targets;

// The grasp to execute: with no image, the first planned grasp of the first image that has one; with an image,
// its `rank`-th planned grasp (0 = the best). Throws InputError naming t.path and saying what is missing.
PlannedGrasp SelectGrasp(const Targets& t, const std::optional<std::string>& image, int rank = 0);

// Every problem of a grasp's waypoints, each naming the waypoint: joint limits (t.options.arm), joints that do not
// give the stated pose (more than 0.5 mm), the workspace (t.options.workspace), the table (fingers above it by at
// least t.options.table_clearance_mm), the order (pre-grasp and lift above the grasp). Empty when the grasp may be
// executed.
std::vector<std::string> CheckWaypoints(const PlannedGrasp& g, const Targets& t);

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

// `grasp execute`'s request (its options by the same names).
struct ExecuteRequest {
  std::string targets;             // grasp-targets/1
  std::string image;               // empty: the first image with a planned grasp
  int rank = 0;                    // which planned grasp of that image (0 = the best)
  bool dry_run = false;            // check the waypoints; send nothing
  std::string port;                // the arm's serial device (or a simulated arm's link); needed unless dry_run
  std::string log;                 // the packet log (empty: TARGETS.execute.jsonl)
  double answer_timeout_ms = 300;  // longest wait for one answer
  ExecuteOptions run;              // the moves: speed, tolerance, timeout, homing, alarms; cancellation, progress
  std::string LogPath() const { return log.empty() ? targets + ".execute.jsonl" : log; }
};

// The request's grasp (SelectGrasp) and every problem of its waypoints (CheckWaypoints). Throws InputError for a
// targets file that cannot be read or a grasp it does not have.
struct CheckedGrasp {
  PlannedGrasp grasp;
  std::vector<std::string> problems;
};
CheckedGrasp SelectAndCheckGrasp(const ExecuteRequest& request);

// "grasp N of image ID:" and a line per waypoint: its name, pose (mm, deg), joints and gripper; lines end in "\n".
std::string FormatWaypoints(const PlannedGrasp& g);
// "error: PROBLEM" for each problem, then "nothing sent: the grasp fails N check(s)"; lines end in "\n".
std::string FormatProblems(const std::vector<std::string>& problems);

// Sending a grasp: the execution's result, the packet log it went to, and the log's own failure (a line that could
// not be written), kept to be reported after the result.
struct ExecuteReport {
  ExecuteResult result;
  std::string log_path;
  std::optional<OutputError> log_error;
};
// Executes `g` on the arm at request.port (ArmLink), the packets logged to request.LogPath(). Throws InputError
// "--port is required unless --dry-run" when there is no port, LinkError or OutputError when the device or the log
// cannot be opened.
ExecuteReport ExecuteOnPort(const PlannedGrasp& g, const ExecuteRequest& request);
// Where and why a run stopped, whether the queue was force-stopped, the log, and the log's own failure; lines end
// in "\n".
std::string FormatStop(const ExecuteReport& r);

struct SimArmOptions;
// Executes g on a simulated arm served for the run on a pseudo-terminal at `link` (sim_arm.h), the packets logged
// to log_path. The server is stopped before it returns.
ExecuteResult ExecuteOnSimulatedArm(const PlannedGrasp& g, const std::string& link, const std::string& log_path,
                                    const SimArmOptions& sim, const ExecuteOptions& opt = {});

}  // namespace grasp::arm
