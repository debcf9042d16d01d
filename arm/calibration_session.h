// A hand-eye calibration session on a Dobot Magician with a fixed camera (eye_to_hand): the arm carries the marker
// through at least six built-in poses spread over the workspace and the tool angle, then through the poses the
// calibration planner finds most informative; at each pose it waits until two pose read-backs 100 ms apart agree
// within 0.1 mm, grabs a frame, detects the marker and records the view with the pose read back. The recording is
// appended atomically after every view and solved after every view; the session stops at `poses` views, or early
// once the translation standard deviation of base_from_camera reaches `target_mm`.
//
// Session folder: recording.json (grasp-recording/1), views/view_NNN.png (the frames of recorded views; NNN is
// the attempt's number), session.json (grasp-session/1: every attempt, its pose, where it came from and what
// happened), solve.json (grasp-session-solve/1, the last solve: base_from_camera, flange_from_marker, standard
// deviations, rms, and the error against the truth when the frames are simulated). Written in the order frame, recording, session, so a
// session killed at any point resumes (`resume`) with no view lost or duplicated.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <grasp/arm/dobot_client.h>
#include <grasp/kinematics/dobot_kinematics.h>
#include <grasp/calibrate/hand_eye.h>
#include <grasp/calibrate/markers.h>
#include <grasp/core/json_io.h>  // nlohmann::json: SessionResult::solve

namespace grasp::arm {

// The truth of a simulated scene, which the session writes into the recording's "truth":
//   {"base_from_camera": [[4x4]], "flange_from_marker": [[4x4]], "seed", "source"}
struct FrameTruth {
  Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_from_marker = Eigen::Isometry3d::Identity();
  uint64_t seed = 0;   // of the simulated scene
  std::string source;  // what simulated it ("grasp calibrate session --capture sim")
};

// Where frames come from.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // A frame taken now (the arm is at rest); `view` numbers the attempt (the simulated camera keys its noise by it).
  // Throws LinkError (or InputError) when no frame comes.
  virtual cv::Mat Grab(int view) = 0;
  virtual std::string Describe() const = 0;
  // The truth of a simulated scene (none for real cameras): written into the recording.
  virtual std::optional<FrameTruth> Truth() const { return std::nullopt; }
};

// An OpenCV capture: a device index ("0") or a device path or URL ("/dev/video2"). A few frames are read and the
// last one kept, so the frame is not one the driver buffered before the arm stopped.
std::unique_ptr<FrameSource> OpenCvCaptureSource(const std::string& spec);
// A folder another program fills with numbered frames (frame_000123.png, 123.jpg, ...): Grab waits for a frame
// newer than any seen before (up to `timeout`) and returns the highest-numbered one.
std::unique_ptr<FrameSource> FolderSource(const std::filesystem::path& dir, std::chrono::milliseconds timeout);

// The simulated camera: the scene of `grasp synth-recording`'s generator for `seed` (a D435-like camera above the
// Dobot's workspace, the marker on the tool, both poses drawn from the seed), rendered from the simulated arm's
// true pose (read from the state file `grasp sim-arm` keeps beside its link: LINK.state.json), with pixel noise
// keyed by (seed, view) so that a resumed session sees the same frames.
struct SimCameraScene {
  Intrinsics intrinsics;
  Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_from_marker = Eigen::Isometry3d::Identity();
};
// The marker sits `marker_z_m` above the flange (the height the session is told).
SimCameraScene MakeSimCameraScene(const calibrate::MarkerSpec& marker, uint64_t seed, double marker_z_m);
std::unique_ptr<FrameSource> SimCameraSource(const std::string& arm_link, const calibrate::MarkerSpec& marker,
                                             uint64_t seed, double marker_z_m);
// The state file of a simulated arm served at `link`.
std::string SimArmStatePath(const std::string& link);

struct SessionOptions {
  calibrate::MarkerSpec marker;
  CameraFile camera;
  double marker_z_m = 0;            // the marker's height above the flange (the 4-axis arm cannot observe it)
  int poses = 20;                   // views to record
  std::optional<double> target_mm;  // stop once the translation stddev of base_from_camera is at most this
  std::filesystem::path out_dir;
  bool resume = false;
  double min_z_mm = -50;  // planned poses lower than this are not used (keep the marker above the table)
  double speed_pct = 50;
  double move_timeout_s = 30;
  double settle_mm = 0.1;
  std::chrono::milliseconds settle_interval{100};
  int settle_tries = 50;
  kinematics::DobotGeometry arm;
  std::function<bool()> cancelled;
  std::function<void(const std::string&)> say;
};

struct SessionResult {
  int attempts = 0, views = 0;
  std::vector<std::string> skipped;  // attempts without a view, and why
  bool reached_target = false;
  std::optional<calibrate::HandEyeReport> report;  // the last successful solve
  nlohmann::json solve;                            // what solve.json holds
};

// The built-in poses a session starts with (x, y, z mm, r deg): eight, spread over the workspace in front of the
// base and over the tool angle.
std::vector<kinematics::DobotPose> BuiltInSessionPoses();

// Runs (or resumes) a session. Throws InputError for bad options or a folder that holds another session (without
// `resume`), LinkError / TimeoutError / AlarmError when the arm fails (the queue is force-stopped first).
SessionResult RunCalibrationSession(DobotClient& arm, FrameSource& frames, const SessionOptions& opt);

// `grasp calibrate session`'s request (its options by the same names), as text where the command line gives text.
struct SessionRequest {
  std::string port;           // the arm's serial device (or a simulated arm's link)
  std::string capture;        // an OpenCV capture index or device, a folder filled with numbered frames, or "sim"
  std::string camera;         // camera file (empty with capture "sim": the simulated camera's)
  std::string camera_format;  // json | ros | opencv | visp (empty: from the extension)
  std::string marker;         // the marker's JSON (empty: the 50 mm ChArUco board of grasp synth-recording)
  std::string out;            // the session folder
  double target_mm = 0;       // stop early at this translation stddev of base_from_camera (0: off)
  uint64_t seed = 0;          // capture "sim": the simulated scene's seed
  double answer_timeout_ms = 300;
  SessionOptions session;  // marker_z_m, poses, resume, speed_pct, move_timeout_s, cancelled, say; the rest from above
};
// Runs the request: the marker, the camera and the frames it names, the session folder created, the arm opened on
// `port` with its packet log in out/arm_log.jsonl, then RunCalibrationSession. `started` is told one line
// ("calibration session: FRAMES, arm on PORT, N views -> OUT\n") once all is open, before the first move. Throws
// InputError "--camera is required unless --capture sim" or naming the option that is wrong, LinkError when the arm
// or the capture cannot be opened, OutputError when a file cannot be written (the packet log: after the session,
// whose own files are then written).
SessionResult RunSessionRequest(const SessionRequest& request, const std::function<void(const std::string&)>& started);
// What a session's end says: "N views recorded in M attempts (K skipped)" (", target reached" when it was) and, when
// the recording determines the calibration, where the solve is and the command that writes the calibration file
// from `out`'s recording; lines end in "\n".
std::string FormatSessionEnd(const SessionResult& r, const std::string& out);

}  // namespace grasp::arm
