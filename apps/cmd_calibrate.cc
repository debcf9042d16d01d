// grasp calibrate [verify | plan | import] | synth-recording | bench calibrate: option binding, one call into
// grasp::calibrate (calibrate_request.h), sim (synth_recording.h) or bench (bench_calibrate.h), and printing.
#include <iostream>

#include <opencv2/core/utility.hpp>

#include "apps/app_io.h"
#include "apps/app_util.h"
#include <grasp/bench/bench_calibrate.h>
#include <grasp/bench/bench_calibrate_io.h>
#include <grasp/calibrate/calibrate_recording_io.h>
#include <grasp/calibrate/calibrate_request.h>
#include <grasp/calibrate/calibration_plan_io.h>
#include <grasp/sim/synth_recording.h>

namespace grasp::app {
using namespace sim;
using namespace calibrate;

namespace {

// The views of a recording where the marker was not found.
void Warn(const std::string& line) { std::cerr << line << "\n"; }

// grasp calibrate (no subcommand): solve a recording, write the calibration.
void AddSolve(CLI::App* cal, std::vector<Command>& cmds) {
  auto o = std::make_shared<CalibrateRequest>();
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
  RealOption(cal->add_option("--corner-sigma-px", o->corner_sigma_px, "Expected corner noise (pixels)"),
             NumberRange::Positive(100));
  cal->add_flag("--no-loo", o->no_loo, "Skip the leave-one-out residuals");
  cmds.push_back({cal, [o]() {
                    const CalibrateResult res = CalibrateFiles(*o, Warn);
                    std::cerr << FormatCalibrationSummary(res.calibration) << "wrote " << o->out << " ("
                              << res.report.views_used << " views, " << res.report.corners_used << " corners)\n";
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
                    Emit(ToJson(VerifyCalibrationFiles(o->recording, o->calibration, Warn)), o->json);
                    return 0;
                  }});
}

void AddPlan(CLI::App* cal, std::vector<Command>& cmds) {
  struct Opts : PlanPosesRequest {
    std::string out;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = cal->add_subcommand(
      "plan", "Propose the next Dobot poses that add the most information to a recording (D-optimal, joint limits)");
  sub->add_option("--recording", o->recording, "Recording so far (eye_to_hand, Dobot)")->required();
  sub->add_option("--calibration", o->calibration, "Current calibration (else solved from the recording)");
  IntOption(sub->add_option("--count", o->plan.count, "Poses to propose"), NumberRange::Closed(1, 100));
  sub->add_option("--out", o->out, "Write the plan (grasp-calibration-plan/1 JSON) here");
  cmds.push_back({sub, [o]() {
                    Emit(ToJson(PlanPosesForRecording(*o, Warn)), o->out);
                    return 0;
                  }});
}

void AddImport(CLI::App* cal, std::vector<Command>& cmds) {
  auto o = std::make_shared<ImportRequest>();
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
                    const Recording r = ImportRecordingFiles(*o);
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
  struct Opts : SynthRecordingOptions {
    std::string out, motion_name = "dobot", images;
    bool no_height = false;
  };
  auto o = std::make_shared<Opts>();
  CLI::App* sub = app.add_subcommand(
      "synth-recording", "A synthetic hand-eye recording with a known answer (Dobot Magician, camera above the table)");
  sub->add_option("--out", o->out, "Recording to write (JSON)")->required();
  IntOption(sub->add_option("--poses", o->num_poses, "Number of views"), NumberRange::Closed(2, 10000));
  sub->add_option("--motion", o->motion_name, "dobot | 6dof | collinear (degenerate: all poses on one line)")
      ->check(CLI::IsMember({"dobot", "6dof", "collinear"}));
  RealOption(sub->add_option("--corner-noise-px", o->corner_noise_px, "Corner noise (pixels)"),
             NumberRange::NonNegative(100));
  RealOption(sub->add_option("--robot-noise-mm", o->robot_noise_mm, "Arm repeatability (mm, per axis)"),
             NumberRange::NonNegative(100));
  RealOption(sub->add_option("--robot-noise-deg", o->robot_noise_deg, "Arm rotation noise (degrees)"),
             NumberRange::NonNegative(90));
  sub->add_flag("--no-height", o->no_height, "Do not record the marker's height on the flange");
  sub->add_option("--images", o->images, "Render images into this folder (else corner observations are stored)");
  SeedOption(sub->add_option("--seed", o->seed, "Seed"));
  cmds.push_back({sub, [o]() {
                    o->motion = SynthMotionFromString(o->motion_name, "--motion");
                    o->give_marker_height = !o->no_height;
                    if (!o->images.empty()) o->image_dir = o->images;
                    const SynthRecording s = MakeSynthRecording(*o);
                    SaveSynthRecording(s, *o, o->out);
                    std::cerr << "wrote " << o->out << " (" << s.recording.views.size() << " views)\n";
                    return 0;
                  }});
}

void AddBenchCalibrate(CLI::App& bench, std::vector<Command>& cmds) {
  struct Opts : bench::BenchCalibrateOptions {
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
  cmds.push_back(
      {sub, [o]() {
         cv::setNumThreads(1);
         o->dof6 = !o->no_dof6;
         Emit(ToJson(bench::RunBenchCalibrate(*o, [](const std::string& name) { std::cerr << name << " done\n"; })),
              o->out);
         return 0;
       }});
}

}  // namespace grasp::app
