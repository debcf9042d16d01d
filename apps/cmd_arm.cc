// grasp sim-arm | execute: the Dobot Magician over its serial protocol, real or simulated on a pseudo-terminal.
#include <atomic>
#include <csignal>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "apps/app_util.h"
#include <grasp/arm/dobot_client.h>
#include <grasp/arm/execute.h>
#include <grasp/arm/calibration_session.h>
#include <grasp/arm/sim_arm.h>
#include <grasp/calibrate/importers.h>
#include <grasp/calibrate/markers_io.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/core/camera.h>

namespace grasp::app {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void OnSignal(int) { g_interrupted.store(true); }

void CatchInterrupts() {
  struct sigaction sa {};
  sa.sa_handler = OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: a blocking poll returns so the flag is seen
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// The client's settings every arm command shares (--answer-timeout-ms).
arm::ClientOptions ClientOptionsFor(double answer_timeout_ms) {
  arm::ClientOptions co;
  co.answer_timeout = std::chrono::milliseconds(static_cast<long>(answer_timeout_ms));
  return co;
}

std::string Fixed(double v, int p = 2) {
  std::ostringstream o;
  o << std::fixed << std::setprecision(p) << v;
  return o.str();
}

}  // namespace

void AddSimArm(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string link = "dobot.pty";
    double time_scale = 1;
    uint64_t seed = 0;
    double repeatability = 0.2;
    std::vector<std::string> faults, offsets;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "sim-arm", "A simulated Dobot Magician answering its serial protocol on a pseudo-terminal (until Ctrl-C)");
  sub->add_option("--link", o->link, "Symbolic link to the pseudo-terminal's device (the --port of other commands)");
  RealOption(
      sub->add_option("--time-scale", o->time_scale, "Simulated seconds per second (10: moves ten times faster)"),
      NumberRange::Closed(0.01, 1000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed of the arm's repeatability errors"));
  RealOption(
      sub->add_option("--repeatability-mm", o->repeatability, "Error of the reported pose (about this much at most)"),
      NumberRange::Closed(0, 10));
  sub->add_option("--joint-offset", o->offsets,
                  "A mis-homed joint, JOINT=DEG (e.g. j2=1.5): its sensed angle is off by DEG from the planned one");
  sub->add_option("--fault", o->faults,
                  "Inject a fault at the N-th SetPTPCmd: drop-byte:N, corrupt-byte:N, no-answer:N, alarm-in-move:N, "
                  "vanish:N");
  cmds.push_back({sub, [o]() {
                    arm::SimArmOptions so;
                    so.time_scale = o->time_scale, so.seed = o->seed, so.repeatability_mm = o->repeatability;
                    for (const std::string& f : o->faults) {
                      try {
                        so.faults.push_back(arm::ParseFault(f));
                      } catch (const std::invalid_argument& e) {
                        throw InputError(std::string("--fault: ") + e.what());
                      }
                    }
                    for (const std::string& s : o->offsets) {
                      try {
                        const arm::JointOffset j = arm::ParseJointOffset(s);
                        so.joint_offset_deg[j.joint] = j.deg;
                      } catch (const std::invalid_argument& e) {
                        throw InputError(std::string("--joint-offset: ") + e.what());
                      }
                    }
                    CatchInterrupts();
                    arm::ServeSimArm(o->link, so, g_interrupted, [&](const std::string& dev) {
                      std::cout << "simulated Dobot Magician on " << dev << " (time x" << o->time_scale
                                << "); Ctrl-C to stop\n"
                                << std::flush;
                    });
                    std::cout << "simulated arm stopped\n";
                    return 0;
                  }});
}

void AddExecute(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string targets, port, image, log;
    int rank = 0;
    bool dry_run = false, home = false, clear_alarms = false;
    double speed = 30, tolerance = 0.5, move_timeout = 30, answer_timeout_ms = 300;
  };
  auto o = std::make_shared<Opts>();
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
  RealOption(sub->add_option("--speed-pct", o->speed, "Velocity and acceleration ratio of every move"),
             NumberRange::Closed(1, 100));
  sub->add_flag("--home", o->home, "Home the arm first");
  sub->add_flag("--clear-alarms", o->clear_alarms, "Clear alarms present before the start (else they stop the run)");
  RealOption(sub->add_option("--tolerance-mm", o->tolerance, "Read-back pose against its target"),
             NumberRange::Closed(0.01, 20));
  RealOption(sub->add_option("--move-timeout-s", o->move_timeout, "Longest wait for one move"),
             NumberRange::Closed(0.1, 600));
  RealOption(sub->add_option("--answer-timeout-ms", o->answer_timeout_ms, "Longest wait for one answer"),
             NumberRange::Closed(10, 10000));
  sub->add_option("--log", o->log, "JSON-lines log of every packet (default: TARGETS.execute.jsonl)");
  cmds.push_back(
      {sub, [o]() {
         const arm::TargetsFile t = arm::LoadTargets(o->targets);
         const arm::PlannedGrasp g =
             arm::SelectGrasp(t, o->image.empty() ? std::nullopt : std::optional<std::string>(o->image), o->rank);
         std::cout << "grasp " << g.index << " of image " << g.image_id << ":\n";
         for (const arm::Waypoint& w : g.waypoints)
           std::cout << "  " << std::left << std::setw(10) << w.name << " (" << Fixed(w.pose.x_mm) << ", "
                     << Fixed(w.pose.y_mm) << ", " << Fixed(w.pose.z_mm) << ") mm  r " << Fixed(w.pose.r_deg)
                     << " deg  J " << Fixed(w.joints.j1_deg) << " " << Fixed(w.joints.j2_deg) << " "
                     << Fixed(w.joints.j3_deg) << " " << Fixed(w.joints.j4_deg) << "  gripper " << w.gripper << "\n";
         const std::vector<std::string> problems = arm::CheckWaypoints(g, t);
         if (!problems.empty()) {
           for (const std::string& p : problems) std::cerr << "error: " << p << "\n";
           std::cerr << "nothing sent: the grasp fails " << problems.size() << " check(s)\n";
           return 2;
         }
         std::cout << "every waypoint passes the limits, workspace and table checks\n";
         if (o->dry_run) {
           std::cout << "dry run: nothing sent\n";
           return 0;
         }
         if (o->port.empty()) throw InputError("--port is required unless --dry-run");
         const std::string log_path = o->log.empty() ? o->targets + ".execute.jsonl" : o->log;
         CatchInterrupts();
         arm::ArmLink link(o->port, log_path, ClientOptionsFor(o->answer_timeout_ms));
         arm::ExecuteOptions eo;
         eo.speed_pct = o->speed, eo.tolerance_mm = o->tolerance, eo.move_timeout_s = o->move_timeout;
         eo.home = o->home, eo.clear_alarms = o->clear_alarms;
         eo.cancelled = []() { return g_interrupted.load(); };
         eo.on_step = [](const std::string& s) { std::cout << "  " << s << "\n" << std::flush; };
         const arm::ExecuteResult r = arm::Execute(link.client, g, eo);
         if (r.ok) {
           std::cout << "executed: every waypoint within " << o->tolerance << " mm (log " << log_path << ")\n";
           link.log.ThrowIfFailed();  // an incomplete log: exit 1 naming it
           return 0;
         }
         std::cerr << "error: stopped at " << r.failed_step << ": " << r.cause << "\n"
                   << (r.queue_stopped ? "the arm's queue was force-stopped"
                                       : "the force stop could not be confirmed: use the emergency stop")
                   << " (log " << log_path << ")\n";
         try {
           link.log.ThrowIfFailed();
         } catch (const OutputError& e) {
           std::cerr << "error: " << e.what() << "\n";
         }
         return g_interrupted.load() ? 130 : 1;
       }});
}

void AddCalibrateSession(CLI::App& app, std::vector<Command>& cmds) {
  CLI::App* cal = app.get_subcommand("calibrate");
  struct Opts {
    std::string port, capture, camera, camera_format, marker, out, link;
    double marker_z_m = -1, speed = 50, move_timeout = 30, answer_timeout_ms = 300;
    int poses = 20;
    double target_mm = 0;
    uint64_t seed = 0;
    bool resume = false;
  };
  auto o = std::make_shared<Opts>();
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
  RealOption(sub->add_option("--marker-z-m", o->marker_z_m, "The marker's measured height above the flange (metres)"),
             NumberRange::Closed(-0.5, 0.5))
      ->required();
  IntOption(sub->add_option("--poses", o->poses, "Views to record"), NumberRange::Closed(6, 200));
  RealOption(sub->add_option("--target-mm", o->target_mm,
                             "Stop early once the translation stddev of base_from_camera is at most this (0: off)"),
             NumberRange::NonNegative(1000));
  sub->add_option("--out", o->out, "Session folder")->required();
  sub->add_flag("--resume", o->resume, "Continue the session in --out");
  SeedOption(sub->add_option("--seed", o->seed, "--capture sim: the simulated scene's seed"));
  RealOption(sub->add_option("--speed-pct", o->speed, "Velocity and acceleration ratio of the moves"),
             NumberRange::Closed(1, 100));
  RealOption(sub->add_option("--move-timeout-s", o->move_timeout, "Longest wait for one move"),
             NumberRange::Closed(0.1, 600));
  RealOption(sub->add_option("--answer-timeout-ms", o->answer_timeout_ms, "Longest wait for one answer"),
             NumberRange::Closed(10, 10000));
  // Registered in front: `grasp calibrate` itself is parsed too when its subcommand is.
  cmds.insert(
      cmds.begin(),
      {sub, [o]() {
         calibrate::MarkerSpec marker = sim::SynthRecordingOptions::DefaultMarker();
         if (!o->marker.empty()) {
           marker = calibrate::MarkerSpecFromJson(ParseJsonText(o->marker, "--marker"), "--marker");
         }
         calibrate::CameraModel camera;
         if (!o->camera.empty()) {
           camera = calibrate::ReadCameraModel(
               o->camera, o->camera_format.empty()
                              ? calibrate::CameraFileFormatOf(o->camera)
                              : calibrate::CameraFileFormatFromString(o->camera_format, "--camera-format"));
         } else if (o->capture == "sim") {
           camera.intrinsics = arm::MakeSimCameraScene(marker, o->seed, o->marker_z_m).intrinsics;
         } else {
           throw InputError("--camera is required unless --capture sim");
         }
         std::unique_ptr<arm::FrameSource> frames;
         if (o->capture == "sim")
           frames = arm::SimCameraSource(o->port, marker, o->seed, o->marker_z_m);
         else if (std::filesystem::is_directory(o->capture))
           frames = arm::FolderSource(o->capture, std::chrono::seconds(10));
         else
           frames = arm::OpenCvCaptureSource(o->capture);
         CreateOutputFolder(o->out);
         CatchInterrupts();
         arm::ArmLink link(o->port, (std::filesystem::path(o->out) / "arm_log.jsonl").string(),
                           ClientOptionsFor(o->answer_timeout_ms));
         arm::SessionOptions so;
         so.marker = marker, so.camera = camera, so.marker_z_m = o->marker_z_m, so.poses = o->poses;
         if (o->target_mm > 0) so.target_mm = o->target_mm;
         so.out_dir = o->out, so.resume = o->resume, so.speed_pct = o->speed, so.move_timeout_s = o->move_timeout;
         so.cancelled = []() { return g_interrupted.load(); };
         so.say = [](const std::string& s) { std::cout << s << "\n" << std::flush; };
         std::cout << "calibration session: " << frames->Describe() << ", arm on " << o->port << ", " << o->poses
                   << " views -> " << o->out << "\n";
         const arm::SessionResult r = arm::RunCalibrationSession(link.client, *frames, so);
         link.log.ThrowIfFailed();  // the session's own files are written; its packet log is not whole: exit 1
         std::cout << r.views << " views recorded in " << r.attempts << " attempts (" << r.skipped.size() << " skipped)"
                   << (r.reached_target ? ", target reached" : "") << "\n";
         if (!r.report) {
           std::cerr << "error: the recording does not determine the calibration yet: "
                     << r.solve.value("message", std::string("too few views")) << "\n";
           return 2;
         }
         std::cout << "solve: " << (std::filesystem::path(o->out) / "solve.json").string()
                   << "; the calibration file: grasp calibrate --recording "
                   << (std::filesystem::path(o->out) / "recording.json").string() << " --out calibration.json\n";
         return 0;
       }});
}

}  // namespace grasp::app
