#include <grasp/calibrate/calibrate_request.h>

#include <sstream>
#include <vector>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/hand_eye.h>
#include <grasp/calibrate/markers_io.h>
#include <grasp/calibrate/recording_io.h>
#include <grasp/core/io_util.h>

namespace grasp::calibrate {

Recording LoadRecordingForCalibration(const std::filesystem::path& path, const WarnHook& warn) {
  std::vector<std::string> failed;
  Recording r = LoadRecordingWithCorners(path, &failed);
  if (!failed.empty() && warn) {
    std::string line = "marker not found in " + std::to_string(failed.size()) + " view(s):";
    for (const auto& f : failed) line += " " + f;
    warn(line + " (left out)");
  }
  return r;
}

void CalibrateRequest::Check() const {
  if (recording.empty() || out.empty())
    throw InputError("grasp calibrate: --recording and --out are required (or a subcommand: verify, plan, import)");
}

CalibrateResult CalibrateFiles(const CalibrateRequest& request, const WarnHook& warn) {
  request.Check();
  const CalibrateResult res = CalibrateRecordingFile(request, warn);
  SaveCalibration(res.calibration, request.out);
  return res;
}

CalibrateResult CalibrateRecordingFile(const CalibrateRequest& request, const WarnHook& warn) {
  if (request.recording.empty()) throw InputError("grasp calibrate: --recording is required");
  CalibrateOptions co;
  if (std::isfinite(request.marker_z_m)) co.marker_z_in_flange_m = request.marker_z_m;
  if (std::isfinite(request.camera_z_m)) co.camera_z_in_flange_m = request.camera_z_m;
  co.corner_sigma_px = request.corner_sigma_px;
  co.leave_one_out = !request.no_loo;
  return CalibrateRecording(LoadRecordingForCalibration(request.recording, warn), co, request.recording);
}

std::string FormatCalibrationSummary(const HandEyeCalibration& c) {
  std::ostringstream os;
  const Eigen::Isometry3d t = c.setup == HandEyeSetup::kEyeToHand ? c.base_from_camera : c.flange_from_camera;
  os << CameraPoseName(c.setup) << " translation (m): " << t.translation().transpose() << "\n";
  os << "reprojection rms " << c.rms_px << " px, " << c.rms_mm.value_or(NAN) << " mm in the marker plane\n";
  if (c.loo) os << "leave-one-out rms " << c.loo->rms_px << " px, " << c.loo->rms_mm << " mm\n";
  for (const auto& f : c.observability.fixed) os << "fact used: " << f << "\n";
  for (const auto& [k, v] : c.stddev) os << "  stddev " << k << " = " << v << "\n";
  return os.str();
}

Verification VerifyCalibrationFiles(const std::string& recording, const std::string& calibration,
                                    const WarnHook& warn) {
  const Recording r = LoadRecordingForCalibration(recording, warn);
  const HandEyeCalibration c = LoadCalibration(calibration);
  return VerifyCalibration(r, c, calibration);
}

CalibrationPlan PlanPosesForRecording(const PlanPosesRequest& request, const WarnHook& warn) {
  const Recording r = LoadRecordingForCalibration(request.recording, warn);
  const HandEyeProblem p = ProblemFromRecording(r);
  HandEyeEstimate e;
  if (!request.calibration.empty()) {
    e = EstimateFromCalibration(LoadCalibration(request.calibration), HandEyeSetup::kEyeToHand);
  } else {
    HandEyeOptions ho;
    ho.compute_covariance = false;
    const HandEyeReport rep = SolveHandEye(p, ho);
    if (!rep.success) throw InputError(request.recording + ": " + rep.message);
    e = rep.estimate;
  }
  return PlanCalibration(p, e, r.arm.dobot.value_or(kinematics::DobotGeometry{}), request.plan);
}

Recording ImportRecordingFiles(const ImportRequest& request) {
  ImportOptions io;
  io.layout = RecordingLayoutFromString(request.format, "--format");
  if (io.layout != RecordingLayout::kOpen3dv && request.camera.empty())
    throw InputError("grasp calibrate import: --camera is required for --format " + request.format);
  io.dir = request.dir;
  if (!request.camera.empty()) io.camera = request.camera;
  io.camera_format = CameraFileFormatFromString(request.camera_format, "--camera-format");
  io.marker = MarkerSpecFromText(request.marker, "--marker");
  io.setup = HandEyeSetupFromString(request.setup, "--setup");
  const Recording r = ImportRecording(io);
  SaveRecording(r, request.out);
  return r;
}

}  // namespace grasp::calibrate
