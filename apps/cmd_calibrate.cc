// grasp calibrate [verify | plan | import] | synth-recording | bench calibrate
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/core/utility.hpp>

#include "apps/app_util.h"
#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/calibration_plan.h>
#include <grasp/calibrate/importers.h>
#include <grasp/calibrate/hand_eye.h>
#include <grasp/calibrate/recording.h>
#include <grasp/calibrate/synth_recording.h>
#include <grasp/core/io_util.h>

namespace grasp::app {

namespace {

using namespace grasp::calib;

nlohmann::json NullIfNan(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// Loads a recording and detects its corners where only images are stored.
Recording LoadRecordingWithCorners(const std::string& path) {
  Recording r = LoadRecording(path);
  const auto failed = DetectCorners(&r);
  if (!failed.empty()) {
    std::cerr << "marker not found in " << failed.size() << " view(s):";
    for (const auto& f : failed) std::cerr << " " << f;
    std::cerr << " (left out)\n";
  }
  return r;
}

HandEyeCalibration ToCalibration(const Recording& r, const HandEyeReport& rep) {
  HandEyeCalibration c;
  c.setup = r.setup;
  if (r.setup == HandEyeSetup::kEyeToHand) {
    c.base_from_camera = rep.estimate.camera_pose;
    c.flange_from_marker = rep.estimate.marker_pose;
  } else {
    c.flange_from_camera = rep.estimate.camera_pose;
    c.base_from_marker = rep.estimate.marker_pose;
  }
  c.intrinsics = r.camera.intrinsics;
  c.distortion = r.camera.distortion;
  if (r.facts.table_plane) c.table_plane_in_base = Plane{Eigen::Vector3d::UnitZ(), -r.facts.table_plane->z_in_base_m};
  c.stddev = rep.stddev;
  c.rms_px = rep.rms_px;
  c.rms_mm = rep.rms_mm;
  c.loo = rep.loo;
  c.observability = rep.observability;
  c.arm = r.arm;
  c.solver = {{"closed_form", ToString(rep.closed_form)}, {"initial_cost", rep.initial_cost}, {"final_cost", rep.final_cost},
              {"iterations", rep.iterations},   {"views", rep.views_used},          {"corners", rep.corners_used}};
  return c;
}

void PrintSummary(const HandEyeCalibration& c, std::ostream& os) {
  const Eigen::Isometry3d t = c.setup == HandEyeSetup::kEyeToHand ? c.base_from_camera : c.flange_from_camera;
  const std::string name = c.setup == HandEyeSetup::kEyeToHand ? "base_from_camera" : "flange_from_camera";
  os << name << " translation (m): " << t.translation().transpose() << "\n";
  os << "reprojection rms " << c.rms_px << " px, " << c.rms_mm.value_or(NAN) << " mm in the marker plane\n";
  if (c.loo) os << "leave-one-out rms " << c.loo->rms_px << " px, " << c.loo->rms_mm << " mm\n";
  for (const auto& f : c.observability.fixed) os << "fact used: " << f << "\n";
  for (const auto& [k, v] : c.stddev) os << "  stddev " << k << " = " << v << "\n";
}

double Percentile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

struct ErrStats {
  std::vector<double> rot, trans;
  int failures = 0;
  nlohmann::json Json(int trials) const {
    // A method that failed in more than half the trials has no meaningful median: null.
    if (static_cast<int>(rot.size()) * 2 < trials)
      return {{"rot_err_deg_median", nullptr}, {"rot_err_deg_p90", nullptr}, {"trans_err_mm_median", nullptr},
              {"trans_err_mm_p90", nullptr}, {"failures", failures}};
    // Failures count as infinitely wrong in the percentiles.
    std::vector<double> r = rot, t = trans;
    for (int i = 0; i < failures; ++i) r.push_back(INFINITY), t.push_back(INFINITY);
    return {{"rot_err_deg_median", NullIfNan(Percentile(r, 0.5))},
            {"rot_err_deg_p90", NullIfNan(Percentile(r, 0.9))},
            {"trans_err_mm_median", NullIfNan(Percentile(t, 0.5))},
            {"trans_err_mm_p90", NullIfNan(Percentile(t, 0.9))},
            {"failures", failures}};
  }
};

}  // namespace

void AddCalibrate(CLI::App& app, std::vector<Command>& cmds) {
  CLI::App* cal = app.add_subcommand(
      "calibrate", "Hand-eye calibration from a recording (subcommands: verify, plan, import)");
  cal->require_subcommand(0, 1);
  struct Opts {
    std::string recording, out, report;
    double marker_z_m = NAN, camera_z_m = NAN;
    double sigma_px = 0.5;
    bool no_loo = false;
  };
  auto o = std::make_shared<Opts>();
  cal->add_option("--recording", o->recording, "Recording (grasp-recording/1 JSON)");
  cal->add_option("--out", o->out, "Calibration to write (grasp-calibration/1 JSON)");
  cal->add_option("--marker-z-m", o->marker_z_m,
                  "eye_to_hand: the marker's measured height on the flange (metres), overrides the recording's fact");
  cal->add_option("--camera-z-m", o->camera_z_m,
                  "eye_in_hand: the camera's measured height on the flange (metres), overrides the recording's fact");
  cal->add_option("--corner-sigma-px", o->sigma_px, "Expected corner noise (pixels)")->check(CLI::PositiveNumber);
  cal->add_flag("--no-loo", o->no_loo, "Skip the leave-one-out residuals");

  // verify
  struct VOpts {
    std::string recording, calibration, json;
  };
  auto vo = std::make_shared<VOpts>();
  CLI::App* verify = cal->add_subcommand(
      "verify", "Project where a calibration says the marker is onto each image of a recording; report the error");
  verify->add_option("--recording", vo->recording, "Recording")->required();
  verify->add_option("--calibration", vo->calibration, "Calibration")->required();
  verify->add_option("--json", vo->json, "Write the per-view report here");
  cmds.push_back({verify, [vo]() {
                    const Recording r = LoadRecordingWithCorners(vo->recording);
                    const HandEyeCalibration c = LoadCalibration(vo->calibration);
                    if (c.setup != r.setup)
                      throw InputError(vo->calibration + ": setup " + ToString(c.setup) + " but the recording is " +
                                       ToString(r.setup));
                    HandEyeProblem p = ProblemFromRecording(r);
                    p.camera.intrinsics = c.intrinsics;
                    p.camera.distortion = c.distortion;
                    HandEyeEstimate e;
                    e.camera_pose = r.setup == HandEyeSetup::kEyeToHand ? c.base_from_camera : c.flange_from_camera;
                    e.marker_pose = r.setup == HandEyeSetup::kEyeToHand ? c.flange_from_marker : c.base_from_marker;
                    nlohmann::json views = nlohmann::json::array();
                    double sp = 0, sm = 0, worst = 0;
                    int n = 0;
                    for (int i = 0; i < p.NumViews(); ++i) {
                      const ViewResiduals vr = ViewErrors(p, i, e);
                      double vp = 0, vm = 0, vmax = 0;
                      for (size_t k = 0; k < vr.px.size(); ++k) {
                        vp += vr.px[k] * vr.px[k];
                        vm += vr.mm[k] * vr.mm[k];
                        vmax = std::max(vmax, vr.px[k]);
                      }
                      sp += vp, sm += vm, n += static_cast<int>(vr.px.size());
                      worst = std::max(worst, vmax);
                      views.push_back({{"view", p.view_names[i]},
                                       {"corners", vr.px.size()},
                                       {"rms_px", std::sqrt(vp / vr.px.size())},
                                       {"max_px", vmax},
                                       {"rms_mm", std::sqrt(vm / vr.px.size())}});
                    }
                    const nlohmann::json j = {{"views", views},
                                              {"rms_px", n ? std::sqrt(sp / n) : NAN},
                                              {"rms_mm", n ? std::sqrt(sm / n) : NAN},
                                              {"max_px", worst}};
                    if (!vo->json.empty()) WriteFileAtomic(vo->json, j.dump(2) + "\n");
                    std::cout << j.dump(2) << "\n";
                    return 0;
                  }});

  // plan
  struct POpts {
    std::string recording, calibration, out;
    int count = 5;
  };
  auto po = std::make_shared<POpts>();
  CLI::App* plan = cal->add_subcommand(
      "plan", "Propose the next Dobot poses that add the most information to a recording (D-optimal, joint limits)");
  plan->add_option("--recording", po->recording, "Recording so far (eye_to_hand, Dobot)")->required();
  plan->add_option("--calibration", po->calibration, "Current calibration (else solved from the recording)");
  plan->add_option("--count", po->count, "Poses to propose")->check(CLI::Range(1, 100));
  plan->add_option("--out", po->out, "Write the plan (JSON) here");
  cmds.push_back({plan, [po]() {
                    const Recording r = LoadRecordingWithCorners(po->recording);
                    const HandEyeProblem p = ProblemFromRecording(r);
                    HandEyeEstimate e;
                    if (!po->calibration.empty()) {
                      const HandEyeCalibration c = LoadCalibration(po->calibration);
                      e.camera_pose = c.base_from_camera;
                      e.marker_pose = c.flange_from_marker;
                    } else {
                      HandEyeOptions ho;
                      ho.compute_covariance = false;
                      const HandEyeReport rep = SolveHandEye(p, ho);
                      if (!rep.success) throw InputError(po->recording + ": " + rep.message);
                      e = rep.estimate;
                    }
                    PlanCalibrationOptions opt;
                    opt.count = po->count;
                    const CalibrationPlan pl = PlanCalibration(p, e, r.arm.dobot.value_or(DobotGeometry{}), opt);
                    nlohmann::json poses = nlohmann::json::array();
                    for (const auto& q : pl.poses)
                      poses.push_back({{"joints_deg", {q.joints.j1_deg, q.joints.j2_deg, q.joints.j3_deg, q.joints.j4_deg}},
                                       {"dobot", {{"x_mm", q.pose.x_mm}, {"y_mm", q.pose.y_mm}, {"z_mm", q.pose.z_mm},
                                                  {"r_deg", q.pose.r_deg}}},
                                       {"log_det_after", q.log_det_after},
                                       {"min_eigenvalue_after", q.min_eigenvalue_after}});
                    const nlohmann::json j = {{"criterion", "D-optimal (log det of the information)"},
                                              {"log_det_before", pl.log_det_before},
                                              {"min_eigenvalue_before", pl.min_eigenvalue_before},
                                              {"poses", poses}};
                    if (!po->out.empty()) WriteFileAtomic(po->out, j.dump(2) + "\n");
                    std::cout << j.dump(2) << "\n";
                    return 0;
                  }});

  // import
  struct IOpts {
    std::string format, dir, camera, camera_format = "ros", marker, setup = "eye_in_hand", out;
  };
  auto io = std::make_shared<IOpts>();
  CLI::App* imp = cal->add_subcommand("import", "Convert a recording in another tool's layout to grasp-recording/1");
  imp->add_option("--format", io->format, "koide | visp | open3dv (decompressed; intrinsics from its param.txt)")
      ->required()
      ->check(CLI::IsMember({"koide", "visp", "open3dv"}));
  imp->add_option("--dir", io->dir, "The recording's folder")->required();
  imp->add_option("--camera", io->camera, "Intrinsics file (koide, visp)");
  imp->add_option("--camera-format", io->camera_format, "ros (camera_info YAML) | opencv | visp (XML)")
      ->check(CLI::IsMember({"ros", "opencv", "visp"}));
  imp->add_option("--marker", io->marker, "Marker description (JSON object, as in a recording's \"marker\")")
      ->required();
  imp->add_option("--setup", io->setup, "eye_in_hand | eye_to_hand (visp)");
  imp->add_option("--out", io->out, "Recording to write")->required();
  cmds.push_back({imp, [io]() {
                    if (io->format != "open3dv" && io->camera.empty())
                      throw InputError("grasp calibrate import: --camera is required for --format " + io->format);
                    nlohmann::json mj0;
                    if (io->format == "open3dv") {
                      try {
                        mj0 = nlohmann::json::parse(io->marker);
                      } catch (const std::exception& e) {
                        throw InputError("--marker: not JSON (" + std::string(e.what()) + ")");
                      }
                      Recording r = ImportOpen3dv(io->dir, MarkerSpecFromJson(mj0, "--marker"),
                                                  HandEyeSetupFromString(io->setup, "--setup"));
                      for (auto& v : r.views) v.image = std::filesystem::absolute(r.Resolve(v.image)).string();
                      SaveRecording(r, io->out);
                      std::cerr << "wrote " << io->out << " (" << r.views.size() << " views)\n";
                      return 0;
                    }
                    const CameraModel cam = io->camera_format == "ros"      ? ReadRosCameraInfo(io->camera)
                                            : io->camera_format == "opencv" ? ReadOpenCvCamera(io->camera)
                                                                            : ReadVispCamera(io->camera);
                    nlohmann::json mj;
                    try {
                      mj = nlohmann::json::parse(io->marker);
                    } catch (const std::exception& e) {
                      throw InputError("--marker: not JSON (" + std::string(e.what()) + ")");
                    }
                    const MarkerSpec m = MarkerSpecFromJson(mj, "--marker");
                    Recording r = io->format == "koide"
                                      ? ImportKoide(io->dir, cam, m)
                                      : ImportVisp(io->dir, cam, m, HandEyeSetupFromString(io->setup, "--setup"));
                    // Image paths absolute, so the recording can live anywhere.
                    for (auto& v : r.views) v.image = std::filesystem::absolute(r.Resolve(v.image)).string();
                    SaveRecording(r, io->out);
                    std::cerr << "wrote " << io->out << " (" << r.views.size() << " views)\n";
                    return 0;
                  }});

  cmds.push_back({cal, [o, cal]() {
                    if (o->recording.empty() || o->out.empty())
                      throw InputError("grasp calibrate: --recording and --out are required (or a subcommand: " +
                                       std::string("verify, plan, import)"));
                    (void)cal;
                    Recording r = LoadRecordingWithCorners(o->recording);
                    if (std::isfinite(o->marker_z_m)) r.facts.marker_z_in_flange_m = o->marker_z_m;
                    if (std::isfinite(o->camera_z_m)) r.facts.camera_z_in_flange_m = o->camera_z_m;
                    std::vector<std::string> dropped;
                    const HandEyeProblem p = ProblemFromRecording(r, &dropped);
                    HandEyeOptions ho;
                    ho.corner_sigma_px = o->sigma_px;
                    ho.leave_one_out = !o->no_loo;
                    const HandEyeReport rep = SolveHandEye(p, ho);
                    if (!rep.success) {
                      std::string words;
                      for (const auto& w : rep.observability.unobservable) words += "\n  unobservable: " + w;
                      if (!rep.observability.eigenvalues.empty()) {
                        std::ostringstream ev;
                        ev.precision(3);
                        for (double e : rep.observability.eigenvalues) ev << " " << e;
                        words += "\n  eigenvalues of the information matrix (scaled):" + ev.str();
                      }
                      throw InputError(o->recording + ": " + rep.message + words);
                    }
                    const HandEyeCalibration c = ToCalibration(r, rep);
                    SaveCalibration(c, o->out);
                    PrintSummary(c, std::cerr);
                    std::cerr << "wrote " << o->out << " (" << rep.views_used << " views, " << rep.corners_used
                              << " corners)\n";
                    return 0;
                  }});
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
  sub->add_option("--poses", o->poses, "Number of views")->check(CLI::Range(2, 10000));
  sub->add_option("--motion", o->motion, "dobot | 6dof | collinear (degenerate: all poses on one line)")
      ->check(CLI::IsMember({"dobot", "6dof", "collinear"}));
  sub->add_option("--corner-noise-px", o->px, "Corner noise (pixels)");
  sub->add_option("--robot-noise-mm", o->mm, "Arm repeatability (mm, per axis)");
  sub->add_option("--robot-noise-deg", o->deg, "Arm rotation noise (degrees)");
  sub->add_flag("--no-height", o->no_height, "Do not record the marker's height on the flange");
  sub->add_option("--images", o->images, "Render images into this folder (else corner observations are stored)");
  sub->add_option("--seed", o->seed, "Seed");
  cmds.push_back({sub, [o]() {
                    SynthRecordingOptions so;
                    so.num_poses = o->poses;
                    so.motion = o->motion == "dobot" ? SynthMotion::kDobot
                                                     : o->motion == "6dof" ? SynthMotion::kSixDof : SynthMotion::kCollinear;
                    so.corner_noise_px = o->px;
                    so.robot_noise_mm = o->mm;
                    so.robot_noise_deg = o->deg;
                    so.give_marker_height = !o->no_height;
                    so.seed = o->seed;
                    if (!o->images.empty()) so.image_dir = o->images;
                    SynthRecording s = MakeSynthRecording(so);
                    // Image paths are relative to the recording's folder.
                    if (!o->images.empty()) {
                      const auto rel = std::filesystem::relative(std::filesystem::absolute(o->images),
                                                                 std::filesystem::absolute(o->out).parent_path());
                      for (auto& v : s.recording.views) v.image = (rel / v.image).string();
                    }
                    SaveRecording(s.recording, o->out);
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
  sub->add_option("--trials", o->trials, "Trials per setting")->check(CLI::Range(1, 10000));
  sub->add_option("--seed", o->seed, "Seed");
  sub->add_flag("--json", o->json, "Print JSON (the default prints it too)");
  sub->add_flag("--no-dof6", o->no_dof6, "Only the 4-axis settings");
  sub->add_option("--out", o->out, "Also write the JSON here");
  cmds.push_back({sub, [o]() {
                    cv::setNumThreads(1);
                    using clock = std::chrono::steady_clock;
                    const auto t0 = clock::now();
                    nlohmann::json settings = nlohmann::json::array();
                    const std::vector<std::string> methods = OpenCvMethods();
                    std::vector<bool> dof6s = {false};
                    if (!o->no_dof6) dof6s.push_back(true);
                    for (bool dof6 : dof6s)
                      for (int n : {10, 20, 40})
                        for (double px : {0.3, 1.0}) {
                          ErrStats ours;
                          std::map<std::string, ErrStats> cv_stats;
                          double ms_ours = 0;
                          for (int t = 0; t < o->trials; ++t) {
                            SynthRecordingOptions so;
                            so.motion = dof6 ? SynthMotion::kSixDof : SynthMotion::kDobot;
                            so.num_poses = n;
                            so.corner_noise_px = px;
                            so.robot_noise_mm = 0.2;
                            so.robot_noise_deg = 0.05;
                            // 4-axis: every method gets the marker's height; 6-DOF needs none, so none gets it.
                            so.give_marker_height = !dof6;
                            so.seed = o->seed * 1000003 + t * 7 + (dof6 ? 500000 : 0) + n * 31 + (px > 0.5 ? 1 : 0);
                            const SynthRecording s = MakeSynthRecording(so);
                            const HandEyeProblem p = ProblemFromRecording(s.recording);
                            HandEyeOptions ho;
                            ho.corner_sigma_px = px;
                            ho.compute_covariance = false;
                            const auto t1 = clock::now();
                            const HandEyeReport rep = SolveHandEye(p, ho);
                            ms_ours += std::chrono::duration<double, std::milli>(clock::now() - t1).count();
                            if (rep.success) {
                              ours.rot.push_back(RotationErrorDeg(rep.estimate.camera_pose, s.base_from_camera));
                              ours.trans.push_back(TranslationErrorMm(rep.estimate.camera_pose, s.base_from_camera));
                            } else {
                              ++ours.failures;
                            }
                            const auto cm = CameraFromMarkerPnP(p);
                            for (const auto& m : methods) {
                              auto e = SolveOpenCv(p, m, cm);
                              ErrStats& st = cv_stats[m];
                              if (!e) {
                                ++st.failures;
                                continue;
                              }
                              const HandEyeEstimate f = ApplyHeightFact(p, *e);
                              const double re = RotationErrorDeg(f.camera_pose, s.base_from_camera);
                              const double te = TranslationErrorMm(f.camera_pose, s.base_from_camera);
                              if (!std::isfinite(re) || !std::isfinite(te)) {
                                ++st.failures;
                                continue;
                              }
                              st.rot.push_back(re);
                              st.trans.push_back(te);
                            }
                          }
                          char name[64];
                          std::snprintf(name, sizeof(name), "%s-n%d-px%.1f", dof6 ? "dof6" : "dof4", n, px);
                          nlohmann::json cvj = nlohmann::json::object();
                          for (const auto& m : methods) cvj[m] = cv_stats[m].Json(o->trials);
                          nlohmann::json oj = ours.Json(o->trials);
                          oj["ms_per_solve"] = ms_ours / o->trials;
                          settings.push_back({{"name", name},
                                              {"poses", n},
                                              {"corner_noise_px", px},
                                              {"height_given", !dof6},
                                              {"ours", oj},
                                              {"opencv", cvj}});
                          std::cerr << name << " done\n";
                        }
                    const nlohmann::json j = {
                        {"bench", "calibrate"},
                        {"trials", o->trials},
                        {"seed", o->seed},
                        {"robot_noise_mm", 0.2},
                        {"robot_noise_deg", 0.05},
                        {"marker", ToJson(SynthRecordingOptions::DefaultMarker())},
                        {"error_of", "base_from_camera"},
                        {"seconds", std::chrono::duration<double>(clock::now() - t0).count()},
                        {"settings", settings}};
                    if (!o->out.empty()) WriteFileAtomic(o->out, j.dump(2) + "\n");
                    std::cout << j.dump(2) << "\n";
                    return 0;
                  }});
}

}  // namespace grasp::app
