// From a recording to a calibration file and back: what `grasp calibrate` and `grasp calibrate verify` do, as
// library calls (the CLI only parses options and prints).
//
// The verification report (`grasp-verification/1`, written by `grasp calibrate verify --json`):
//   {"format": "grasp-verification/1",
//    "views": [{"view", "corners", "rms_px", "max_px", "rms_mm"}], "rms_px", "rms_mm", "max_px"}
// (rms over every corner; null where no corner was seen).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/hand_eye.h>
#include <grasp/calibrate/recording.h>

namespace grasp::calibrate {

// LoadRecording, then DetectCorners where only images are stored; the views where the marker was not found are
// returned in `not_found` (they are left out of the solve).
Recording LoadRecordingWithCorners(const std::filesystem::path& path, std::vector<std::string>* not_found);

// The calibration file's content from a successful solve of `r` (defined in calibrate_recording_io.cc: it writes
// the solver's report, HandEyeCalibration::solver, as JSON).
HandEyeCalibration CalibrationFromReport(const Recording& r, const HandEyeReport& report);

// The estimate a calibration holds for `setup` (eye_to_hand: base_from_camera and flange_from_marker).
HandEyeEstimate EstimateFromCalibration(const HandEyeCalibration& c, HandEyeSetup setup);

// A failed solve's detail beyond its message: one line per unobservable direction and the information matrix's
// eigenvalues (each line starting "\n  ").
std::string SolveFailureDetails(const HandEyeReport& report);

struct CalibrateOptions {
  std::optional<double> marker_z_in_flange_m;  // overrides the recording's fact (eye_to_hand)
  std::optional<double> camera_z_in_flange_m;  // overrides the recording's fact (eye_in_hand)
  double corner_sigma_px = 0.5;
  bool leave_one_out = true;
};

struct CalibrateResult {
  HandEyeReport report;
  HandEyeCalibration calibration;    // valid when report.success
  std::vector<std::string> dropped;  // views with fewer than 4 corners
};

// Applies the overrides to `r`'s facts and solves. Throws InputError naming `where` (the recording) with the
// report's message and SolveFailureDetails when the solve fails.
CalibrateResult CalibrateRecording(Recording r, const CalibrateOptions& options, const std::string& where);

struct ViewVerification {
  std::string view;
  int corners = 0;
  double rms_px = 0, max_px = 0, rms_mm = 0;
};

struct Verification {
  std::vector<ViewVerification> views;
  double rms_px = 0, rms_mm = 0, max_px = 0;  // rms NaN when no corner was seen
};

// Projects where `c` says the marker is onto each view of `r` (with the calibration's intrinsics) and reports the
// errors. Throws InputError naming `calibration_name` when its setup is not the recording's.
Verification VerifyCalibration(const Recording& r, const HandEyeCalibration& c, const std::string& calibration_name);

// The verification report (ToJson, VerificationFromJson) is in calibrate_recording_io.h.

}  // namespace grasp::calibrate
