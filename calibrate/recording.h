// A recorded hand-eye calibration (`grasp-recording/1`): what the arm reported at each view, what the camera saw.
//
//   {"format": "grasp-recording/1",
//    "setup": "eye_to_hand" | "eye_in_hand",
//    "marker": {"kind": "charuco", "cols", "rows", "square_m", "marker_m", "dictionary"}   (calibrate/markers.h)
//    "intrinsics": {"fx","fy","cx","cy","width","height"}, "distortion": [k1, k2, p1, p2, k3],
//    "arm": {"kind": "dobot_magician", "geometry": {...}} | {"kind": "generic_6dof"},
//    "facts": {"marker_z_in_flange_m": 0.012,                    (eye_to_hand: marker height on the flange)
//              "camera_z_in_flange_m": ...,                      (eye_in_hand, 4-axis: camera height on the flange)
//              "table_plane": {"plane_in_camera": {"normal": [3], "offset_m"}, "z_in_base_m", "sigma_m"},
//              "touched_points": [{"p_in_camera": [3], "p_in_base": [3], "sigma_m"}]},      (all optional)
//    "views": [{"name": "000",
//               "dobot": {"x_mm","y_mm","z_mm","r_deg"},   (a Dobot: the firmware's values, mm and degrees)
//               "joints_deg": [j1, j2, j3, j4],            (optional, firmware convention: absolute J3)
//               "base_from_flange": [[4x4]],               (any other arm: metres; one of the two is required)
//               "image": "000.png", "depth": "000_depth.tiff",   (optional, relative to the recording's folder)
//               "corners": [{"id", "u", "v"}, ...]}],      (optional; detected from "image" when absent)
//    "truth": {"base_from_camera", "flange_from_marker", ...}   (synthetic recordings only: the ground truth)}
//
// Transforms are 4x4 row-major `target_from_source` in metres; depth images are z-depth (CV_32F metres or 16-bit
// millimetres).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <grasp/calibrate/calibration_io.h>
#include <grasp/calibrate/markers.h>
#include <grasp/core/json_io.h>  // nlohmann::json: Recording::truth

namespace grasp::calibrate {

struct TablePlaneFact {
  Plane plane_in_camera;   // the table's plane seen by the camera (from depth or a board lying on it)
  double z_in_base_m = 0;  // the table's height in the base frame (touched with the tool)
  double sigma_m = 0.001;
};

struct TouchedPoint {
  Eigen::Vector3d p_in_camera = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_in_base = Eigen::Vector3d::Zero();
  double sigma_m = 0.001;
};

// Facts measured outside the images, which make a 4-axis calibration observable.
struct CalibrationFacts {
  std::optional<double> marker_z_in_flange_m;  // eye_to_hand
  std::optional<double> camera_z_in_flange_m;  // eye_in_hand
  std::optional<TablePlaneFact> table_plane;
  std::vector<TouchedPoint> touched_points;
  bool Any() const { return marker_z_in_flange_m || camera_z_in_flange_m || table_plane || !touched_points.empty(); }
};

struct RecordingView {
  std::string name;
  Eigen::Isometry3d base_from_flange = Eigen::Isometry3d::Identity();
  std::optional<kinematics::DobotPose> dobot;
  std::optional<kinematics::DobotJoints> joints;
  std::string image;  // relative to Recording::folder (or absolute)
  std::string depth;
  std::optional<CornerObservation> corners;
};

struct Recording {
  HandEyeSetup setup = HandEyeSetup::kEyeToHand;
  MarkerSpec marker;
  CameraFile camera;
  ArmDescription arm;
  CalibrationFacts facts;
  std::vector<RecordingView> views;
  // Null unless synthetic: free-form JSON written by the generators (sim/synth_recording.cc,
  // arm/calibration_session.cc) and round-tripped unchanged (recording_io.h).
  nlohmann::json truth;
  std::filesystem::path folder;  // where relative image paths start

  std::filesystem::path Resolve(const std::string& p) const;
};

// The recording's file (ToJson, RecordingFromJson, LoadRecording, SaveRecording) is read and written in
// recording_io.h.

// Fills every view's `corners` that is still empty by detecting the marker in its image. Views whose image has no
// usable detection keep an empty observation; their names come back.
std::vector<std::string> DetectCorners(Recording* r);

}  // namespace grasp::calibrate
