// grasp sim-arm | execute | calibrate session: the Dobot Magician over its serial protocol, real or simulated on a
// pseudo-terminal. Option binding, the calls into grasp::arm (sim_arm.h, execute.h, calibration_session.h), printing.
#include <iostream>

#include "apps/app_util.h"
#include <grasp/arm/calibration_session.h>
#include <grasp/arm/execute.h>
#include <grasp/arm/interrupts.h>
#include <grasp/arm/sim_arm.h>

namespace grasp::app {

// The waits every arm command bounds (--move-timeout-s, --answer-timeout-ms).
static void AddTimeouts(CLI::App* sub, double* move_timeout_s, double* answer_timeout_ms) {
  RealOption(sub->add_option("--move-timeout-s", *move_timeout_s, "Longest wait for one move"),
             NumberRange::Closed(0.1, 600));
  RealOption(sub->add_option("--answer-timeout-ms", *answer_timeout_ms, "Longest wait for one answer"),
             NumberRange::Closed(10, 10000));
}

void AddSimArm(CLI::App& app, std::vector<Command>& cmds) {
  auto o = std::make_shared<arm::SimArmRequest>();
  CLI::App* sub = app.add_subcommand(
      "sim-arm", "A simulated Dobot Magician answering its serial protocol on a pseudo-terminal (until Ctrl-C)");
  sub->add_option("--link", o->link, "Symbolic link to the pseudo-terminal's device (the --port of other commands)");
  RealOption(
      sub->add_option("--time-scale", o->sim.time_scale, "Simulated seconds per second (10: moves ten times faster)"),
      NumberRange::Closed(0.01, 1000));
  SeedOption(sub->add_option("--seed", o->sim.seed, "Seed of the arm's repeatability errors"));
  RealOption(sub->add_option("--repeatability-mm", o->sim.repeatability_mm,
                             "Error of the reported pose (about this much at most)"),
             NumberRange::Closed(0, 10));
  sub->add_option("--joint-offset", o->joint_offsets,
                  "A mis-homed joint, JOINT=DEG (e.g. j2=1.5): its sensed angle is off by DEG from the planned one");
  sub->add_option("--fault", o->faults,
                  "Inject a fault at the N-th SetPTPCmd: drop-byte:N, corrupt-byte:N, no-answer:N, alarm-in-move:N, "
                  "vanish:N");
  cmds.push_back({sub, [o]() {
                    const arm::SimArmOptions so = o->Options();
                    arm::ServeSimArm(o->link, so, arm::CatchInterrupts(), [&](const std::string& dev) {
                      std::cout << "simulated Dobot Magician on " << dev << " (time x" << so.time_scale
                                << "); Ctrl-C to stop\n"
                                << std::flush;
                    });
                    std::cout << "simulated arm stopped\n";
                    return 0;
                  }});
}

void AddExecute(CLI::App& app, std::vector<Command>& cmds) {
  auto o = std::make_shared<arm::ExecuteRequest>();
  CLI::App* sub = app.add_subcommand(
      "execute",
      "Execute a planned grasp on a Dobot Magician: pre-grasp, open, grasp, close, lift, each waypoint "
      "read back; any fault force-stops the queue");
  sub->add_option("--targets", o->targets, "Joint targets (grasp-targets/1, from grasp plan or grasp demo)")
      ->required();
  sub->add_option("--port", o->port, "Serial device of the arm (or the --link of grasp sim-arm)");
  sub->add_option("--image", o->image, "Image id (default: the first image with a planned grasp)");
  IntOption(sub->add_option("--rank", o->rank, "Which planned grasp of that image (0 = the best)"),
            NumberRange::NonNegative(1e6));
  sub->add_flag("--dry-run", o->dry_run, "Check and print the waypoints; send nothing");
  RealOption(sub->add_option("--speed-pct", o->run.speed_pct, "Velocity and acceleration ratio of every move"),
             NumberRange::Closed(1, 100));
  sub->add_flag("--home", o->run.home, "Home the arm first");
  sub->add_flag("--clear-alarms", o->run.clear_alarms,
                "Clear alarms present before the start (else they stop the run)");
  RealOption(sub->add_option("--tolerance-mm", o->run.tolerance_mm, "Read-back pose against its target"),
             NumberRange::Closed(0.01, 20));
  AddTimeouts(sub, &o->run.move_timeout_s, &o->answer_timeout_ms);
  sub->add_option("--log", o->log, "JSON-lines log of every packet (default: TARGETS.execute.jsonl)");
  o->run.cancelled = arm::Interrupted;
  o->run.on_step = [](const std::string& s) { std::cout << "  " << s << "\n" << std::flush; };
  cmds.push_back({sub, [o]() {
                    const arm::CheckedGrasp c = arm::SelectAndCheckGrasp(*o);
                    std::cout << arm::FormatWaypoints(c.grasp);
                    if (!c.problems.empty()) {
                      std::cerr << arm::FormatProblems(c.problems);
                      return 2;
                    }
                    std::cout << "every waypoint passes the limits, workspace and table checks\n";
                    if (o->dry_run) {
                      std::cout << "dry run: nothing sent\n";
                      return 0;
                    }
                    arm::CatchInterrupts();
                    const arm::ExecuteReport r = arm::ExecuteOnPort(c.grasp, *o);
                    if (!r.result.ok) {
                      std::cerr << arm::FormatStop(r);
                      return arm::Interrupted() ? 130 : 1;
                    }
                    std::cout << "executed: every waypoint within " << o->run.tolerance_mm << " mm (log " << r.log_path
                              << ")\n";
                    if (r.log_error) throw *r.log_error;  // an incomplete log: exit 1 naming it
                    return 0;
                  }});
}

void AddCalibrateSession(CLI::App& app, std::vector<Command>& cmds) {
  CLI::App* cal = app.get_subcommand("calibrate");
  auto o = std::make_shared<arm::SessionRequest>();
  CLI::App* sub = cal->add_subcommand(
      "session",
      "Run a whole eye-to-hand calibration session on a Dobot Magician: built-in poses, then the most "
      "informative ones, a view recorded and solved after each; resumable");
  sub->add_option("--port", o->port, "Serial device of the arm (or the --link of grasp sim-arm)")->required();
  sub->add_option("--capture", o->capture,
                  "Frames: an OpenCV capture index or device, a folder another program fills with numbered frames, "
                  "or sim (the simulated camera of the simulated arm at --port)")
      ->required();
  sub->add_option("--camera", o->camera,
                  "Camera description: intrinsics JSON, ROS camera_info YAML, OpenCV camera file or ViSP XML "
                  "(default with --capture sim: the simulated camera's)");
  sub->add_option("--camera-format", o->camera_format, "json | ros | opencv | visp (default: from the extension)")
      ->check(CLI::IsMember({"json", "ros", "opencv", "visp"}));
  sub->add_option("--marker", o->marker,
                  "Marker description (JSON object, as in a recording's \"marker\"; default: the 50 mm ChArUco board "
                  "of grasp synth-recording)");
  RealOption(
      sub->add_option("--marker-z-m", o->session.marker_z_m, "The marker's measured height above the flange (metres)"),
      NumberRange::Closed(-0.5, 0.5))
      ->required();
  IntOption(sub->add_option("--poses", o->session.poses, "Views to record"), NumberRange::Closed(6, 200));
  RealOption(sub->add_option("--target-mm", o->target_mm,
                             "Stop early once the translation stddev of base_from_camera is at most this (0: off)"),
             NumberRange::NonNegative(1000));
  sub->add_option("--out", o->out, "Session folder")->required();
  sub->add_flag("--resume", o->session.resume, "Continue the session in --out");
  SeedOption(sub->add_option("--seed", o->seed, "--capture sim: the simulated scene's seed"));
  RealOption(sub->add_option("--speed-pct", o->session.speed_pct, "Velocity and acceleration ratio of the moves"),
             NumberRange::Closed(1, 100));
  AddTimeouts(sub, &o->session.move_timeout_s, &o->answer_timeout_ms);
  o->session.cancelled = arm::Interrupted;
  o->session.say = [](const std::string& s) { std::cout << s << "\n" << std::flush; };
  // Registered in front: `grasp calibrate` itself is parsed too when its subcommand is.
  cmds.insert(cmds.begin(), {sub, [o]() {
                               arm::CatchInterrupts();
                               const arm::SessionResult r =
                                   arm::RunSessionRequest(*o, [](const std::string& s) { std::cout << s; });
                               std::cout << arm::FormatSessionEnd(r, o->out);
                               if (!r.report)
                                 std::cerr << "error: the recording does not determine the calibration yet: "
                                           << r.solve.value("message", std::string("too few views")) << "\n";
                               return r.report ? 0 : 2;
                             }});
}

}  // namespace grasp::app
