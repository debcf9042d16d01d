// The calibration result file (`grasp-calibration/1`): what `grasp calibrate` writes and `grasp plan` reads.
//
//   {"format": "grasp-calibration/1",
//    "setup": "eye_to_hand" | "eye_in_hand",
//    "base_from_camera": [[4x4]], "flange_from_marker": [[4x4]]          (eye_to_hand)
//    "flange_from_camera": [[4x4]], "base_from_marker": [[4x4]]          (eye_in_hand)
//    "intrinsics": {"fx","fy","cx","cy","width","height"}, "distortion": [k1, k2, p1, p2, k3],
//    "table_plane_in_base": {"normal": [nx, ny, nz], "offset_m": d}      (optional; n.p + d = 0, unit n)
//    "stddev": {"<parameter>": value, ...}   (metres and degrees; only parameters the data determines)
//    "rms_px": ..., "rms_mm": ... (optional),
//    "loo": {"rms_px": ..., "rms_mm": ..., "per_view": [{"view", "rms_px", "rms_mm"}]}   (optional)
//    "observability": {"observable": bool, "fixed": [facts used], "unobservable": [words], "eigenvalues": [...]},
//    "arm": {"kind": "dobot_magician", "geometry": {...DobotGeometry (kinematics/dobot_kinematics.h)...}} | {"kind": "generic_6dof"}
//    "solver": {...free-form report...}}
//
// Matrices are 4x4 row-major, metres, named target_from_source. The base frame of a Dobot Magician is the
// firmware's (x, y, z) frame in metres; its flange frame sits at the tool point the firmware reports (x, y, z)
// and is turned by r about the base's z axis: base_from_flange = Translation(x, y, z) * Rz(r).
#pragma once

#include <array>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <grasp/core/plane.h>
#include <grasp/kinematics/dobot_kinematics.h>
#include <grasp/core/camera.h>
#include <grasp/core/json_io.h>

namespace grasp::calibrate {

// Every file calibrate writes carries its version as "format": "grasp-<name>/<N>"; files written before that key
// was settled may carry it under "schema", which readers still accept (grasp::CheckFormatTag, core/json_io.h).
using grasp::CheckFormatTag;
using grasp::Untagged;

enum class HandEyeSetup { kEyeToHand, kEyeInHand };
std::string ToString(HandEyeSetup s);
HandEyeSetup HandEyeSetupFromString(const std::string& s, const std::string& where);

using grasp::Plane;  // core/plane.h

struct LeaveOneOutView {
  std::string view;
  double rms_px = 0;
  double rms_mm = 0;
};

struct LeaveOneOut {
  double rms_px = 0;  // over every corner of every left-out view, predicted by a solve without that view
  double rms_mm = 0;  // the same residuals in the marker's plane (metres -> millimetres)
  std::vector<LeaveOneOutView> per_view;
};

struct Observability {
  bool observable = true;
  std::vector<std::string> fixed;         // facts supplied to make it observable ("marker z on the flange = ...")
  std::vector<std::string> unobservable;  // directions in words, empty when observable
  std::vector<double> eigenvalues;        // of the information matrix J^T J at the solution, ascending
  double condition = 0;                   // largest / smallest eigenvalue of the free parameters
};

enum class ArmKind { kGeneric6Dof, kDobotMagician };
std::string ToString(ArmKind k);  // "generic_6dof" | "dobot_magician"
// Throws InputError naming `where` for any other string.
ArmKind ArmKindFromString(const std::string& s, const std::string& where);

struct ArmDescription {
  ArmKind kind = ArmKind::kGeneric6Dof;
  std::optional<kinematics::DobotGeometry> dobot;  // present for kDobotMagician
};

struct HandEyeCalibration {
  HandEyeSetup setup = HandEyeSetup::kEyeToHand;
  // eye_to_hand: camera fixed in the base frame, marker on the flange.
  Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_from_marker = Eigen::Isometry3d::Identity();
  // eye_in_hand: camera on the flange, marker fixed in the base frame.
  Eigen::Isometry3d flange_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d base_from_marker = Eigen::Isometry3d::Identity();

  Intrinsics intrinsics;
  std::array<double, 5> distortion{0, 0, 0, 0, 0};  // OpenCV plumb bob k1 k2 p1 p2 k3
  std::optional<Plane> table_plane_in_base;

  std::map<std::string, double> stddev;  // parameter name -> standard deviation (m or deg, named in the key)
  double rms_px = 0;
  std::optional<double> rms_mm;
  std::optional<LeaveOneOut> loo;
  Observability observability;
  ArmDescription arm;
  nlohmann::json solver = nlohmann::json::object();  // free-form solver report

  // The camera in the base frame. For eye_in_hand it moves with the arm: pass the flange pose at the time of the
  // image. For eye_to_hand `base_from_flange` is ignored.
  Eigen::Isometry3d BaseFromCamera(const Eigen::Isometry3d& base_from_flange = Eigen::Isometry3d::Identity()) const;
};

// Dobot pose as the firmware reports it (mm, deg) -> base_from_flange (metres), and back.
Eigen::Isometry3d BaseFromFlange(const kinematics::DobotPose& p);

nlohmann::json MatrixToJson(const Eigen::Isometry3d& t);
// Reads a 4x4 row-major rigid transform (entries within 1000: metres); throws InputError naming `where` and the
// entry's pointer when it is not one.
Eigen::Isometry3d MatrixFromJson(const JsonIn& j);
Eigen::Isometry3d MatrixFromJson(const nlohmann::json& j, const JsonPlace& where);

nlohmann::json DobotGeometryToJson(const kinematics::DobotGeometry& g);
// Every key optional (the Magician's defaults), unknown keys refused: arm lengths positive, offsets of either sign
// (millimetres, within 10 m), limits [min, max] with min < max within +-360 degrees.
kinematics::DobotGeometry DobotGeometryFromJson(const JsonIn& j);
kinematics::DobotGeometry DobotGeometryFromJson(const nlohmann::json& j, const JsonPlace& where);
// {"kind": "dobot_magician" | "generic_6dof", "geometry": {...}} (a Magician without geometry: the defaults).
ArmDescription ArmFromJson(const JsonIn& j);
// {"normal": [nx, ny, nz], "offset_m": d} (n.p + d = 0), normalised on reading; the normal must not be zero.
Plane PlaneFromJson(const JsonIn& j);
Plane PlaneFromJson(const nlohmann::json& j, const JsonPlace& where);
// [k1, k2, p1, p2, k3], each within +-100.
std::array<double, 5> DistortionFromJson(const JsonIn& j);

nlohmann::json ToJson(const HandEyeCalibration& c);
// Unknown keys refused; errors name the value's pointer ("cal.json: /base_from_camera/0/3: must be a number, got
// an object"). Required: format, setup, the setup's two transforms, intrinsics; the rest optional.
HandEyeCalibration CalibrationFromJson(const nlohmann::json& j, const JsonPlace& where);

// Throws InputError naming the file (and field) on a missing file, bad JSON, a wrong format tag, a missing or
// non-rigid transform, or an unobservable calibration (one with "observable": false is never usable).
HandEyeCalibration LoadCalibration(const std::filesystem::path& path);
// Atomic write.
void SaveCalibration(const HandEyeCalibration& c, const std::filesystem::path& path);

}  // namespace grasp::calibrate
