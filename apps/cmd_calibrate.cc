// grasp calibrate [verify | plan | import] | synth-recording | bench calibrate: option parsing, calls into
// grasp::calibrate (calibrate_recording.h, calibration_plan.h, importers.h, synth_recording.h) and bench/bench_calibrate.h
// and printing.
#include <cmath>
#include <iostream>
#include <memory>

#include <opencv2/core/utility.hpp>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/bench/bench_calibrate.h>
#include <grasp/bench/bench_calibrate_io.h>
#include <grasp/calibrate/calibrate_recording.h>
#include <grasp/calibrate/calibrate_recording_io.h>
#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/calibration_plan.h>
#include <grasp/calibrate/calibration_plan_io.h>
#include <grasp/calibrate/hand_eye.h>
#include <grasp/calibrate/importers.h>
#include <grasp/calibrate/markers_io.h>
#include <grasp/calibrate/recording.h>
#include <grasp/calibrate/recording_io.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/core/io_util.h>

namespace grasp::app {
using namespace sim;

namespace {

using namespace grasp::calibrate;

// Loads a recording, detects its corners where only images are stored, and says where the marker was not found.
Recording LoadRecordingVerbose(const std::string& path) {
  std::vector<std::string> failed;
  Recording r = LoadRecordingWithCorners(path, &failed);
  if (!failed.empty()) {
    std::cerr << "marker not found in " << failed.size() << " view(s):";
    for (const auto& f : failed) std::cerr << " " << f;
    std::cerr << " (left out)\n";
  }
  return r;
}

void PrintSummary(const HandEyeCalibration& c, std::ostream& os) {
  const Eigen::Isometry3d t = c.setup == HandEyeSetup::kEyeToHand ? c.base_from_camera : c.flange_from_camera;
  os << CameraPoseName(c.setup) << " translation (m): " << t.translation().transpose() << "\n";
  os << "reprojection rms " << c.rms_px << " px, " << c.rms_mm.value_or(NAN) << " mm in the marker plane\n";
  if (c.loo) os << "leave-one-out rms " << c.loo->rms_px << " px, " << c.loo->rms_mm << " mm\n";
  for (const auto& f : c.observability.fixed) os << "fact used: " << f << "\n";
  for (const auto& [k, v] : c.stddev) os << "  stddev " << k << " = " << v << "\n";
}

MarkerSpec ParseMarkerOption(const std::string& text) {
  return MarkerSpecFromJson(ParseJsonText(text, "--marker"), "--marker");
}

// grasp calibrate (no subcommand): solve a recording, write the calibration.
void AddSolve(CLI::App* cal, std::vector<Command>& cmds) {
  struct Opts {
    std::string recording, out;
    double marker_z_m = NAN, camera_z_m = NAN;
    double sigma_px = 0.5;
    bool no_loo = false;
  };
  auto o = std::make_shared<Opts>();
  cal->add_option("--recording", o->recording, "Recording (grasp-recording/1 JSON)");
  cal->add_option("--out", o->out, "Calibration to write (grasp-calibration/1 JSON)");
  RealOption(cal->add_option(
                 "--marker-z-m", o->marker_z_m,
                 "eye_to_hand: the marker's measured height on the flange (metres), overrides the recording's fact"),
             NumberRange::Closed(-0.5, 0.5));
  RealOption(cal->add_option(
                 "--camera-z-m", o->camera_z_m,
                 "eye_in_hand: the camera's measured height on the flange (metres), overrides the recording's fact"),
             NumberRange::Closed(-0.5, 0.5));
  RealOption(cal->add_option("--corner-sigma-px", o->sigma_px, "Expected corner noise (pixels)"),
             NumberRange::Positive(100));
  cal->add_flag("--no-loo", o->no_loo, "Skip the leave-one-out residuals");
  cmds.push_back({cal, [o]() {
                    if (o->recording.empty() || o->out.empty())
                      throw InputError("grasp calibrate: --recording and --out are required (or a subcommand: " +
                                       std::string("verify, plan, import)"));
                    CalibrateOptions co;
                    if (std::isfinite(o->marker_z_m)) co.marker_z_in_flange_m = o->marker_z_m;
                    if (std::isfinite(o->camera_z_m)) co.camera_z_in_flange_m = o->camera_z_m;
                    co.corner_sigma_px = o->sigma_px;
                    co.leave_one_out = !o->no_loo;
                    const CalibrateResult res =
                        CalibrateRecording(LoadRecordingVerbose(o->recording), co, o->recording);
                    SaveCalibration(res.calibration, o->out);
                    PrintSummary(res.calibration, std::cerr);
                    std::cerr << "wrote " << o->out << " (" << res.report.views_used << " views, "
                              << res.report.corners_used << " corners)\n";
                    return 0;
                  }});
}

void AddVerify(CLI::App* cal, std::vector<Command>& cmds) {
  struct Opts {
    std::string recording, calibration, json;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = cal->add_subcommand(
      "verify", "Project where a calibration says the marker is onto each image of a recording; report the error");
  sub->add_option("--recording", o->recording, "Recording")->required();
  sub->add_option("--calibration", o->calibration, "Calibration")->required();
  sub->add_option("--json", o->json, "Write the per-view report here (grasp-verification/1)");
  cmds.push_back({sub, [o]() {
                    const Recording r = LoadRecordingVerbose(o->recording);
                    const HandEyeCalibration c = LoadCalibration(o->calibration);
                    Emit(ToJson(VerifyCalibration(r, c, o->calibration)), o->json);
                    return 0;
                  }});
}

void AddPlan(CLI::App* cal, std::vector<Command>& cmds) {
  struct Opts {
    std::string recording, calibration, out;
    int count = 5;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = cal->add_subcommand(
      "plan", "Propose the next Dobot poses that add the most information to a recording (D-optimal, joint limits)");
  sub->add_option("--recording", o->recording, "Recording so far (eye_to_hand, Dobot)")->required();
  sub->add_option("--calibration", o->calibration, "Current calibration (else solved from the recording)");
  IntOption(sub->add_option("--count", o->count, "Poses to propose"), NumberRange::Closed(1, 100));
  sub->add_option("--out", o->out, "Write the plan (grasp-calibration-plan/1 JSON) here");
  cmds.push_back({sub, [o]() {
                    const Recording r = LoadRecordingVerbose(o->recording);
                    const HandEyeProblem p = ProblemFromRecording(r);
                    HandEyeEstimate e;
                    if (!o->calibration.empty()) {
                      e = EstimateFromCalibration(LoadCalibration(o->calibration), HandEyeSetup::kEyeToHand);
                    } else {
                      HandEyeOptions ho;
                      ho.compute_covariance = false;
                      const HandEyeReport rep = SolveHandEye(p, ho);
                      if (!rep.success) throw InputError(o->recording + ": " + rep.message);
                      e = rep.estimate;
                    }
                    PlanCalibrationOptions opt;
                    opt.count = o->count;
                    Emit(ToJson(PlanCalibration(p, e, r.arm.dobot.value_or(kinematics::DobotGeometry{}), opt)), o->out);
                    return 0;
                  }});
}

void AddImport(CLI::App* cal, std::vector<Command>& cmds) {
  struct Opts {
    std::string format, dir, camera, camera_format = "ros", marker, setup = "eye_in_hand", out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = cal->add_subcommand("import", "Convert a recording in another tool's layout to grasp-recording/1");
  sub->add_option("--format", o->format, "koide | visp | open3dv (decompressed; intrinsics from its param.txt)")
      ->required()
      ->check(CLI::IsMember({"koide", "visp", "open3dv"}));
  sub->add_option("--dir", o->dir, "The recording's folder")->required();
  sub->add_option("--camera", o->camera, "Intrinsics file (koide, visp)");
  sub->add_option("--camera-format", o->camera_format, "ros (camera_info YAML) | opencv | visp (XML)")
      ->check(CLI::IsMember({"ros", "opencv", "visp"}));
  sub->add_option("--marker", o->marker, "Marker description (JSON object, as in a recording's \"marker\")")
      ->required();
  sub->add_option("--setup", o->setup, "eye_in_hand | eye_to_hand (visp)");
  sub->add_option("--out", o->out, "Recording to write")->required();
  cmds.push_back({sub, [o]() {
                    ImportOptions io;
                    io.layout = RecordingLayoutFromString(o->format, "--format");
                    if (io.layout != RecordingLayout::kOpen3dv && o->camera.empty())
                      throw InputError("grasp calibrate import: --camera is required for --format " + o->format);
                    io.dir = o->dir;
                    if (!o->camera.empty()) io.camera = o->camera;
                    io.camera_format = CameraFileFormatFromString(o->camera_format, "--camera-format");
                    io.marker = ParseMarkerOption(o->marker);
                    io.setup = HandEyeSetupFromString(o->setup, "--setup");
                    const Recording r = ImportRecording(io);
                    SaveRecording(r, o->out);
                    std::cerr << "wrote " << o->out << " (" << r.views.size() << " views)\n";
                    return 0;
                  }});
}

}  // namespace

void AddCalibrate(CLI::App& app, std::vector<Command>& cmds) {
  CLI::App* cal =
      app.add_subcommand("calibrate", "Hand-eye calibration from a recording (subcommands: verify, plan, import)");
  cal->require_subcommand(0, 1);
  AddVerify(cal, cmds);
  AddPlan(cal, cmds);
  AddImport(cal, cmds);
  AddSolve(cal, cmds);
}

void AddSynthRecording(CLI::App& app, std::vector<Command>& cmds) {
  struct Opts {
    std::string out, motion = "dobot", images;
    int poses = 20;
    double px = 0.3, mm = 0.2, deg = 0.05;
    bool no_height = false;
    uint64_t seed = 0;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "synth-recording", "A synthetic hand-eye recording with a known answer (Dobot Magician, camera above the table)");
  sub->add_option("--out", o->out, "Recording to write (JSON)")->required();
  IntOption(sub->add_option("--poses", o->poses, "Number of views"), NumberRange::Closed(2, 10000));
  sub->add_option("--motion", o->motion, "dobot | 6dof | collinear (degenerate: all poses on one line)")
      ->check(CLI::IsMember({"dobot", "6dof", "collinear"}));
  RealOption(sub->add_option("--corner-noise-px", o->px, "Corner noise (pixels)"), NumberRange::NonNegative(100));
  RealOption(sub->add_option("--robot-noise-mm", o->mm, "Arm repeatability (mm, per axis)"),
             NumberRange::NonNegative(100));
  RealOption(sub->add_option("--robot-noise-deg", o->deg, "Arm rotation noise (degrees)"),
             NumberRange::NonNegative(90));
  sub->add_flag("--no-height", o->no_height, "Do not record the marker's height on the flange");
  sub->add_option("--images", o->images, "Render images into this folder (else corner observations are stored)");
  SeedOption(sub->add_option("--seed", o->seed, "Seed"));
  cmds.push_back({sub, [o]() {
                    SynthRecordingOptions so;
                    so.num_poses = o->poses;
                    so.motion = SynthMotionFromString(o->motion, "--motion");
                    so.corner_noise_px = o->px;
                    so.robot_noise_mm = o->mm;
                    so.robot_noise_deg = o->deg;
                    so.give_marker_height = !o->no_height;
                    so.seed = o->seed;
                    if (!o->images.empty()) so.image_dir = o->images;
                    const SynthRecording s = MakeSynthRecording(so);
                    SaveSynthRecording(s, so, o->out);
                    std::cerr << "wrote " << o->out << " (" << s.recording.views.size() << " views)\n";
                    return 0;
                  }});
}

void AddBenchCalibrate(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts {
    int trials = 50;
    uint64_t seed = 0;
    bool json = false, no_dof6 = false;
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = bench.add_subcommand(
      "calibrate", "Hand-eye accuracy on seeded synthetic Dobot recordings: ours against OpenCV's methods (JSON)");
  IntOption(sub->add_option("--trials", o->trials, "Trials per setting"), NumberRange::Closed(1, 10000));
  SeedOption(sub->add_option("--seed", o->seed, "Seed"));
  sub->add_flag("--json", o->json, "Print JSON (the default prints it too)");
  sub->add_flag("--no-dof6", o->no_dof6, "Only the 4-axis settings");
  sub->add_option("--out", o->out, "Also write the JSON here");
  cmds.push_back({sub, [o]() {
                    cv::setNumThreads(1);
                    bench::BenchCalibrateOptions bo;
                    bo.trials = o->trials;
                    bo.seed = o->seed;
                    bo.dof6 = !o->no_dof6;
                    const bench::BenchCalibrateResult r =
                        bench::RunBenchCalibrate(bo, [](const std::string& name) { std::cerr << name << " done\n"; });
                    Emit(ToJson(r), o->out);
                    return 0;
                  }});
}

}  // namespace grasp::app
