// The `grasp calibrate` verbs as calls on files, each taking a request of the options by their names: solve a
// recording into a calibration file, verify a calibration against a recording, plan the next poses for a recording,
// import another tool's recording. Recordings are read with their corners detected where only images are stored
// (LoadRecordingWithCorners); the views where the marker was not found are told to a `warn` hook, one line.
#pragma once

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include <grasp/calibrate/calibrate_recording.h>
#include <grasp/calibrate/calibration_plan.h>
#include <grasp/calibrate/importers.h>
#include <grasp/calibrate/recording.h>

namespace grasp::calibrate {

// One line for a person (no newline), e.g. "marker not found in 2 view(s): view_3 view_7 (left out)".
using WarnHook = std::function<void(const std::string&)>;

// LoadRecordingWithCorners, telling `warn` (when set) which views were left out, when there are any: the recording
// as these verbs read it.
Recording LoadRecordingForCalibration(const std::filesystem::path& path, const WarnHook& warn);

// `grasp calibrate`'s request (its options by the same names).
struct CalibrateRequest {
  std::string recording, out;                 // the recording to solve, the calibration to write
  double marker_z_m = NAN, camera_z_m = NAN;  // overrides of the recording's facts (NaN: none)
  double corner_sigma_px = 0.5;
  bool no_loo = false;  // skip the leave-one-out residuals
  // Throws InputError unless both files are named ("grasp calibrate: --recording and --out are required ...").
  void Check() const;
};
// Checks the request, solves the recording (CalibrateRecording) and writes the calibration to `out`. Throws
// InputError for a recording that cannot be read or solved, OutputError when the calibration cannot be written.
CalibrateResult CalibrateFiles(const CalibrateRequest& request, const WarnHook& warn);
// The same solve, nothing written (request.out unused): the Python module's calibrate.
CalibrateResult CalibrateRecordingFile(const CalibrateRequest& request, const WarnHook& warn);

// What `grasp calibrate` says about a calibration, a line each: the camera's translation, the reprojection rms, the
// leave-one-out rms (when computed), the facts used and each parameter's standard deviation.
std::string FormatCalibrationSummary(const HandEyeCalibration& c);

// VerifyCalibration of the calibration file against the recording file (the recording read first).
Verification VerifyCalibrationFiles(const std::string& recording, const std::string& calibration, const WarnHook& warn);

// `grasp calibrate plan`'s request: the recording so far (eye_to_hand, a Dobot), the current calibration (empty:
// solved from the recording) and the planner's options (count: poses to propose).
struct PlanPosesRequest {
  std::string recording, calibration;
  PlanCalibrationOptions plan;
};
// The next poses for the recording (PlanCalibration, the recording's Dobot geometry or the default), from the
// calibration's estimate or, without one, from a solve of the recording. Throws InputError naming the recording
// when that solve fails.
CalibrationPlan PlanPosesForRecording(const PlanPosesRequest& request, const WarnHook& warn);

// `grasp calibrate import`'s request, as text (its options by the same names): the layout (koide | visp | open3dv),
// the recording's folder, the intrinsics file and its format (ros | opencv | visp), the marker's JSON, the setup
// (eye_in_hand | eye_to_hand) and the recording to write.
struct ImportRequest {
  std::string format, dir, camera, camera_format = "ros", marker, setup = "eye_in_hand", out;
};
// Imports the recording (ImportRecording) and writes it to `out`. Throws InputError naming the option that is
// wrong ("--format", "grasp calibrate import: --camera is required for --format koide", "--camera-format",
// "--marker", "--setup") or the file that cannot be read, OutputError when the recording cannot be written.
Recording ImportRecordingFiles(const ImportRequest& request);

}  // namespace grasp::calibrate
