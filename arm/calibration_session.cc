#include <grasp/arm/calibration_session.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>
#include <sstream>
#include <thread>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/calibration_plan.h>
#include <grasp/calibrate/importers.h>
#include <grasp/calibrate/markers_io.h>
#include <grasp/calibrate/recording.h>
#include <grasp/calibrate/recording_io.h>
#include <grasp/sim/synth_recording.h>
#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::arm {

namespace fs = std::filesystem;

namespace {

constexpr const char* kSessionFormat = "grasp-session/1";
constexpr const char* kSolveFormat = "grasp-session-solve/1";  // solve.json

std::string ViewName(int attempt) {
  char b[32];
  std::snprintf(b, sizeof b, "view_%03d", attempt);
  return b;
}

nlohmann::json PoseJson(const kinematics::DobotPose& p) {
  return {{"x_mm", p.x_mm}, {"y_mm", p.y_mm}, {"z_mm", p.z_mm}, {"r_deg", p.r_deg}};
}

kinematics::DobotPose PoseFromJson(const JsonIn& j) {
  kinematics::DobotPose p;
  j.Object({"x_mm", "y_mm", "z_mm", "r_deg"});
  const NumberRange mm = NumberRange::Any(1e4);
  j.Get("x_mm", &p.x_mm, mm), j.Get("y_mm", &p.y_mm, mm), j.Get("z_mm", &p.z_mm, mm);
  j.Get("r_deg", &p.r_deg, NumberRange::Closed(-360, 360));
  return p;
}

// A recording's "truth" (calibration_session.h; null when there is none).
nlohmann::json TruthJson(const std::optional<FrameTruth>& t) {
  if (!t) return nullptr;
  return {{"base_from_camera", calibrate::MatrixToJson(t->base_from_camera)},
          {"flange_from_marker", calibrate::MatrixToJson(t->flange_from_marker)},
          {"seed", t->seed},
          {"source", t->source}};
}

double Dist(const Pose& a, const Pose& b) {
  return std::sqrt(std::pow(a.x - b.x, 2) + std::pow(a.y - b.y, 2) + std::pow(a.z - b.z, 2));
}

class OpenCvSource : public FrameSource {
 public:
  explicit OpenCvSource(const std::string& spec) : spec_(spec) {
    const bool index = !spec.empty() && std::all_of(spec.begin(), spec.end(), ::isdigit);
    const bool ok = index ? cap_.open(std::stoi(spec)) : cap_.open(spec);
    if (!ok || !cap_.isOpened()) throw LinkError("--capture " + spec + ": OpenCV cannot open this camera");
  }
  cv::Mat Grab(int) override {
    cv::Mat f;
    for (int i = 0; i < 5; ++i) cap_.read(f);  // drop what the driver buffered while the arm moved
    if (f.empty()) throw LinkError("--capture " + spec_ + ": no frame (the camera stopped sending)");
    return f.clone();
  }
  std::string Describe() const override { return "OpenCV capture " + spec_; }

 private:
  std::string spec_;
  cv::VideoCapture cap_;
};

class FolderFrames : public FrameSource {
 public:
  FolderFrames(fs::path dir, std::chrono::milliseconds timeout) : dir_(std::move(dir)), timeout_(timeout) {
    if (!fs::is_directory(dir_)) throw InputError("capture folder " + dir_.string() + ": not a folder");
    last_ = Newest().first;
  }
  cv::Mat Grab(int) override {
    const auto deadline = std::chrono::steady_clock::now() + timeout_;
    while (true) {
      const auto [n, path] = Newest();
      if (n > last_) {
        std::this_thread::sleep_for(std::chrono::milliseconds(50));  // let the writer finish the file
        const cv::Mat img = cv::imread(path.string(), cv::IMREAD_COLOR);
        if (!img.empty()) {
          last_ = n;
          return img;
        }
      }
      if (std::chrono::steady_clock::now() > deadline)
        throw LinkError("--capture " + dir_.string() + ": no new numbered frame within " +
                        std::to_string(timeout_.count()) + " ms");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  std::string Describe() const override { return "numbered frames in " + dir_.string(); }

 private:
  std::pair<long, fs::path> Newest() const {
    static const std::regex kNum(R"((\d+)\.(png|jpg|jpeg|bmp|tif|tiff)$)", std::regex::icase);
    std::pair<long, fs::path> best{-1, {}};
    for (const auto& e : fs::directory_iterator(dir_)) {
      std::smatch m;
      const std::string name = e.path().filename().string();
      if (std::regex_search(name, m, kNum)) {
        const long n = std::stol(m[1].str());
        if (n > best.first) best = {n, e.path()};
      }
    }
    return best;
  }
  fs::path dir_;
  std::chrono::milliseconds timeout_;
  long last_ = -1;
};

class SimCamera : public FrameSource {
 public:
  SimCamera(std::string link, calibrate::MarkerSpec marker, uint64_t seed, double marker_z_m)
      : link_(std::move(link)),
        marker_(std::move(marker)),
        seed_(seed),
        scene_(MakeSimCameraScene(marker_, seed, marker_z_m)),
        target_(calibrate::RenderTarget(marker_, sim::kTargetPxPerM)) {}
  cv::Mat Grab(int view) override {
    const std::string path = SimArmStatePath(link_);
    for (int tries = 0;; ++tries) {
      nlohmann::json s;
      try {
        s = ReadJsonFile(path);
      } catch (const InputError& e) {
        throw LinkError("--capture sim: " + std::string(e.what()) + " (is grasp sim-arm running with --link " + link_ +
                        "?)");
      }
      const JsonIn state(s, path);
      bool moving = true;
      state.Get("moving", &moving);
      if (!moving) {
        const std::vector<double> p = state["true_pose"].Numbers(4, NumberRange::Any(1e4), "[x_mm, y_mm, z_mm, r_deg]");
        const kinematics::DobotPose dp{p[0], p[1], p[2], p[3]};
        const Eigen::Isometry3d camera_from_marker =
            scene_.base_from_camera.inverse() * calibrate::BaseFromFlange(dp) * scene_.flange_from_marker;
        return sim::RenderMarkerView(target_, scene_.intrinsics, camera_from_marker, 2.0,
                                     seed_ * 1000003 + static_cast<uint64_t>(view));
      }
      if (tries > 500) throw LinkError("--capture sim: the simulated arm never came to rest");
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  std::string Describe() const override { return "simulated camera (seed " + std::to_string(seed_) + ")"; }
  std::optional<FrameTruth> Truth() const override {
    return FrameTruth{scene_.base_from_camera, scene_.flange_from_marker, seed_,
                      "grasp calibrate session --capture sim"};
  }

 private:
  std::string link_;
  calibrate::MarkerSpec marker_;
  uint64_t seed_;
  SimCameraScene scene_;
  calibrate::TargetImage target_;
};

}  // namespace

std::unique_ptr<FrameSource> OpenCvCaptureSource(const std::string& spec) {
  return std::make_unique<OpenCvSource>(spec);
}
std::unique_ptr<FrameSource> FolderSource(const fs::path& dir, std::chrono::milliseconds timeout) {
  return std::make_unique<FolderFrames>(dir, timeout);
}
std::unique_ptr<FrameSource> SimCameraSource(const std::string& link, const calibrate::MarkerSpec& marker,
                                             uint64_t seed, double marker_z_m) {
  return std::make_unique<SimCamera>(link, marker, seed, marker_z_m);
}
std::string SimArmStatePath(const std::string& link) { return link + ".state.json"; }

SimCameraScene MakeSimCameraScene(const calibrate::MarkerSpec& marker, uint64_t seed, double marker_z_m) {
  sim::SynthRecordingOptions o;
  o.marker = marker;
  o.num_poses = 2;
  o.seed = seed;
  const sim::SynthRecording s = sim::MakeSynthRecording(o);
  SimCameraScene scene{o.intrinsics, s.base_from_camera, s.flange_from_marker};
  scene.flange_from_marker.translation().z() = marker_z_m;  // the height the user measured is the truth here
  return scene;
}

std::vector<kinematics::DobotPose> BuiltInSessionPoses() {
  return {{200, -50, 0, -40},   {260, 40, 20, 30},  {230, 0, 50, 0},   {190, 40, -20, 60},
          {270, -40, -10, -60}, {220, -60, 40, 45}, {250, 60, 0, -30}, {210, 0, -30, 20}};
}

SessionResult RunCalibrationSession(DobotClient& arm, FrameSource& frames, const SessionOptions& opt) {
  if (opt.poses < 6) throw InputError("session: poses must be at least 6 (the built-in start needs them)");
  if (!(opt.marker_z_m >= 0 && opt.marker_z_m < 0.5)) throw InputError("session: marker_z_m must be in [0, 0.5) m");
  if (opt.target_mm && !(*opt.target_mm > 0)) throw InputError("session: target_mm must be positive");
  auto say = [&](const std::string& s) {
    if (opt.say) opt.say(s);
  };
  const fs::path rec_path = opt.out_dir / "recording.json", ses_path = opt.out_dir / "session.json",
                 solve_path = opt.out_dir / "solve.json";
  CreateOutputFolder(opt.out_dir / "views");

  calibrate::Recording rec;
  nlohmann::json attempts = nlohmann::json::array();
  if (fs::exists(rec_path)) {
    if (!opt.resume)
      throw InputError(rec_path.string() + ": the folder holds a session already (resume the session to continue it)");
    rec = calibrate::LoadRecording(rec_path);
    if (fs::exists(ses_path)) {
      const nlohmann::json s = ReadJsonFile(ses_path);
      CheckFormatTag(s, kSessionFormat, ses_path.string());  // "schema" accepted too
      attempts = JsonIn(s, ses_path.string())["attempts"].Array().json();
    }
    // Killed between writing the recording and the session file: the last view's attempt is not listed yet.
    if (!rec.views.empty()) {
      const int last = std::stoi(rec.views.back().name.substr(5));
      while (static_cast<int>(attempts.size()) <= last)
        attempts.push_back({{"attempt", attempts.size()}, {"result", "recorded (restored on resume)"}});
    }
    say("resuming: " + std::to_string(rec.views.size()) + " views recorded in " + std::to_string(attempts.size()) +
        " attempts");
  } else {
    rec.setup = calibrate::HandEyeSetup::kEyeToHand;
    rec.marker = opt.marker;
    rec.camera = opt.camera;
    rec.arm.kind = calibrate::ArmKind::kDobotMagician;
    rec.arm.dobot = opt.arm;
    rec.facts.marker_z_in_flange_m = opt.marker_z_m;
    rec.truth = TruthJson(frames.Truth());
    rec.folder = opt.out_dir;
    calibrate::SaveRecording(rec, rec_path);
  }
  rec.folder = opt.out_dir;

  SessionResult res;
  auto write_session = [&]() {
    const nlohmann::json s = {{"format", kSessionFormat},
                              {"poses", opt.poses},
                              {"target_mm", opt.target_mm ? nlohmann::json(*opt.target_mm) : nlohmann::json()},
                              {"frames", frames.Describe()},
                              {"attempts", attempts}};
    WriteFileAtomic(ses_path, s.dump(1) + "\n");
  };
  // Solves the recording; prints the error and what is still unobservable.
  auto solve = [&]() -> std::optional<calibrate::HandEyeReport> {
    if (rec.views.size() < 3) return std::nullopt;
    calibrate::HandEyeReport r;
    try {
      r = calibrate::SolveHandEye(calibrate::ProblemFromRecording(rec));
    } catch (const InputError& e) {
      say("  not solvable yet: " + std::string(e.what()));
      return std::nullopt;
    }
    nlohmann::json j = {
        {"format", kSolveFormat}, {"views", rec.views.size()}, {"success", r.success}, {"message", r.message}};
    if (!r.success) {
      say("  not solvable yet: " + r.message);
      res.solve = j;
      WriteFileAtomic(solve_path, j.dump(1) + "\n");
      return std::nullopt;
    }
    const double st = 1e3 * std::sqrt(std::pow(r.stddev["base_from_camera.tx_m"], 2) +
                                      std::pow(r.stddev["base_from_camera.ty_m"], 2) +
                                      std::pow(r.stddev["base_from_camera.tz_m"], 2));
    j["base_from_camera"] = calibrate::MatrixToJson(r.estimate.camera_pose);
    j["flange_from_marker"] = calibrate::MatrixToJson(r.estimate.marker_pose);
    j["stddev"] = r.stddev;
    j["translation_stddev_mm"] = st;
    j["rms_px"] = r.rms_px;
    std::ostringstream m;
    m.precision(3);
    m << std::fixed << "  solved on " << rec.views.size() << " views: rms " << r.rms_px
      << " px, base_from_camera translation stddev " << st << " mm";
    if (!rec.truth.is_null() && rec.truth.contains("base_from_camera")) {
      const Eigen::Isometry3d truth = calibrate::MatrixFromJson(
          rec.truth.at("base_from_camera"), JsonPlace(rec_path.string(), "/truth/base_from_camera"));
      const double et = calibrate::TranslationErrorMm(r.estimate.camera_pose, truth);
      const double er = calibrate::RotationErrorDeg(r.estimate.camera_pose, truth);
      j["error_vs_truth"] = {{"translation_mm", et}, {"rotation_deg", er}};
      m << "; against the simulation's truth " << et << " mm, " << er << " deg";
    }
    say(m.str());
    res.solve = j;
    WriteFileAtomic(solve_path, j.dump(1) + "\n");
    res.report = r;
    return r;
  };

  const std::vector<kinematics::DobotPose> built_in = BuiltInSessionPoses();
  std::vector<kinematics::DobotPose> failed;  // poses where the marker was not found
  for (const JsonIn& a : JsonIn(attempts, JsonPlace(ses_path.string()).Key("attempts")).Items()) {
    std::string result;
    a.Get("result", &result);
    if (const auto target = a.Find("target"); target && result.rfind("recorded", 0) != 0)
      failed.push_back(PoseFromJson(*target));
  }
  const auto move_timeout = std::chrono::milliseconds(static_cast<long>(opt.move_timeout_s * 1000));
  try {
    arm.ClearQueue();
    arm.SetJointParams(PtpJointParams{});
    arm.SetCommonParams({static_cast<float>(opt.speed_pct), static_cast<float>(opt.speed_pct)});
    arm.StartQueue();
    std::optional<calibrate::HandEyeReport> last = solve();
    auto reached = [&]() {
      if (!opt.target_mm || !last) return false;
      return res.solve.value("translation_stddev_mm", 1e9) <= *opt.target_mm;
    };
    while (static_cast<int>(rec.views.size()) < opt.poses && !reached()) {
      const int k = static_cast<int>(attempts.size());
      if (k >= 3 * opt.poses)
        throw InputError("stopped after " + std::to_string(k) + " attempts with only " +
                         std::to_string(rec.views.size()) + " views: the camera does not see the marker at most poses");
      if (opt.cancelled && opt.cancelled()) throw CancelledError("interrupted between views");
      // The next pose: built-in first, then the planner's most informative one.
      kinematics::DobotPose target;
      std::string source = "built_in";
      if (k < static_cast<int>(built_in.size()) || !last) {
        target = built_in[k % built_in.size()];
        target.r_deg += 15.0 * (k / static_cast<int>(built_in.size()));  // later rounds turn the tool further
      } else {
        // The planner's best poses, skipping any below min_z (the table) or where the marker was not found before
        // (the planner's estimate may be wrong about what the camera sees); none left: the built-in cycle again.
        calibrate::PlanCalibrationOptions po;
        po.count = 3;
        const calibrate::CalibrationPlan plan =
            calibrate::PlanCalibration(calibrate::ProblemFromRecording(rec), last->estimate, opt.arm, po);
        bool found = false;
        for (const calibrate::PlannedPose& pp : plan.poses) {
          if (pp.pose.z_mm < opt.min_z_mm) continue;
          const kinematics::JointLimitsDeg& L = opt.arm.limits;
          const double q[4] = {pp.joints.j1_deg, pp.joints.j2_deg, pp.joints.j3_deg, pp.joints.j4_deg};
          const double lo[4] = {L.j1_min, L.j2_min, L.j3_min, L.j4_min},
                       hi[4] = {L.j1_max, L.j2_max, L.j3_max, L.j4_max};
          bool near_limit = false;  // within 1 degree of a limit: the firmware's rounding may refuse it
          for (int i = 0; i < 4; ++i) near_limit |= q[i] < lo[i] + 1 || q[i] > hi[i] - 1;
          if (near_limit) continue;
          bool failed_before = false;
          for (const kinematics::DobotPose& f : failed)
            failed_before |=
                std::hypot(std::hypot(f.x_mm - pp.pose.x_mm, f.y_mm - pp.pose.y_mm), f.z_mm - pp.pose.z_mm) < 5 &&
                std::fabs(f.r_deg - pp.pose.r_deg) < 5;
          if (failed_before) continue;
          target = pp.pose, source = "planned", found = true;
          break;
        }
        if (!found) {
          target = built_in[k % built_in.size()];
          target.r_deg += 15.0 * (k / static_cast<int>(built_in.size()));
          source = "built_in (no usable planned pose)";
        }
      }
      nlohmann::json a = {{"attempt", k}, {"source", source}, {"target", PoseJson(target)}};
      std::ostringstream m;
      m.precision(1);
      m << std::fixed << "view " << k << " (" << source << "): (" << target.x_mm << ", " << target.y_mm << ", "
        << target.z_mm << ") mm, r " << target.r_deg << " deg";
      say(m.str());
      PtpCmd c;
      c.mode = PtpMode::kMovjXyz;
      c.x = static_cast<float>(target.x_mm), c.y = static_cast<float>(target.y_mm);
      c.z = static_cast<float>(target.z_mm), c.r = static_cast<float>(target.r_deg);
      arm.WaitForIndex(arm.Ptp(c), move_timeout, opt.cancelled);
      // At rest: two read-backs settle_interval apart agree within settle_mm.
      Pose p = arm.GetPose();
      bool settled = false;
      for (int t = 0; t < opt.settle_tries && !settled; ++t) {
        std::this_thread::sleep_for(opt.settle_interval);
        const Pose q = arm.GetPose();
        settled = Dist(p, q) <= opt.settle_mm;
        p = q;
      }
      if (!settled)
        throw TimeoutError("view " + std::to_string(k) + ": the arm's pose did not settle within " +
                           std::to_string(opt.settle_mm) + " mm");
      const cv::Mat frame = frames.Grab(k);
      const calibrate::CornerObservation obs = calibrate::DetectMarker(frame, opt.marker, opt.camera);
      if (obs.ids.size() < 6) {
        const std::string why = "marker not found (" + std::to_string(obs.ids.size()) + " corners); skipped";
        say("  " + why);
        a["result"] = why;
        res.skipped.push_back(ViewName(k) + ": " + why);
        failed.push_back(target);
        attempts.push_back(a);
        write_session();
        continue;
      }
      const std::string name = ViewName(k);
      const fs::path img = opt.out_dir / "views" / (name + ".png");
      WriteImageAtomic(img, frame);
      calibrate::RecordingView v;
      v.name = name;
      v.dobot = kinematics::DobotPose{p.x, p.y, p.z, p.r};
      v.joints = kinematics::DobotJoints{p.joints[0], p.joints[1], p.joints[2], p.joints[3]};
      v.base_from_flange = calibrate::BaseFromFlange(*v.dobot);
      v.image = "views/" + name + ".png";
      v.corners = obs;
      rec.views.push_back(v);
      calibrate::SaveRecording(rec, rec_path);
      a["result"] = "recorded";
      a["reported"] = PoseJson(*v.dobot);
      a["corners"] = obs.ids.size();
      attempts.push_back(a);
      write_session();
      say("  recorded " + std::to_string(obs.ids.size()) + " corners (" + std::to_string(rec.views.size()) + "/" +
          std::to_string(opt.poses) + " views)");
      last = solve();
    }
    res.reached_target = reached();
  } catch (...) {
    try {
      arm.ForceStopQueue();
    } catch (const std::exception&) {}
    throw;
  }
  res.attempts = static_cast<int>(attempts.size());
  res.views = static_cast<int>(rec.views.size());
  return res;
}

}  // namespace grasp::arm
