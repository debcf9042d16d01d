// A calibration session as `grasp calibrate session` asks for one (calibration_session.h's SessionRequest): the
// marker and camera read from their files, the frame source chosen from --capture, the arm link opened, then
// RunCalibrationSession; and the lines that say how it ended.
#include <grasp/arm/calibration_session.h>

#include <filesystem>

#include <grasp/calibrate/importers.h>
#include <grasp/calibrate/markers_io.h>
#include <grasp/core/io_util.h>
#include <grasp/sim/synth_recording.h>

namespace grasp::arm {

SessionResult RunSessionRequest(const SessionRequest& request, const std::function<void(const std::string&)>& started) {
  const SessionRequest& r = request;
  const double marker_z_m = r.session.marker_z_m;
  calibrate::MarkerSpec marker = sim::SynthRecordingOptions::DefaultMarker();
  if (!r.marker.empty()) marker = calibrate::MarkerSpecFromText(r.marker, "--marker");
  CameraFile camera;
  if (!r.camera.empty()) {
    camera = calibrate::ReadCamera(r.camera, r.camera_format, "--camera-format");
  } else if (r.capture == "sim") {
    camera.intrinsics = MakeSimCameraScene(marker, r.seed, marker_z_m).intrinsics;
  } else {
    throw InputError("--camera is required unless --capture sim");
  }
  std::unique_ptr<FrameSource> frames;
  if (r.capture == "sim")
    frames = SimCameraSource(r.port, marker, r.seed, marker_z_m);
  else if (std::filesystem::is_directory(r.capture))
    frames = FolderSource(r.capture, std::chrono::seconds(10));
  else
    frames = OpenCvCaptureSource(r.capture);
  CreateOutputFolder(r.out);
  ArmLink link(r.port, (std::filesystem::path(r.out) / "arm_log.jsonl").string(),
               ClientOptions::WithAnswerTimeout(r.answer_timeout_ms));
  SessionOptions so = r.session;
  so.marker = marker, so.camera = camera;
  if (r.target_mm > 0) so.target_mm = r.target_mm;
  so.out_dir = r.out;
  if (started)
    started("calibration session: " + frames->Describe() + ", arm on " + r.port + ", " + std::to_string(so.poses) +
            " views -> " + r.out + "\n");
  const SessionResult res = RunCalibrationSession(link.client, *frames, so);
  link.log.ThrowIfFailed();  // the session's own files are written; its packet log is not whole
  return res;
}

std::string FormatSessionEnd(const SessionResult& r, const std::string& out) {
  std::string s = std::to_string(r.views) + " views recorded in " + std::to_string(r.attempts) + " attempts (" +
                  std::to_string(r.skipped.size()) + " skipped)" + (r.reached_target ? ", target reached" : "") + "\n";
  if (r.report)
    s += "solve: " + (std::filesystem::path(out) / "solve.json").string() +
         "; the calibration file: grasp calibrate --recording " +
         (std::filesystem::path(out) / "recording.json").string() + " --out calibration.json\n";
  return s;
}

}  // namespace grasp::arm
