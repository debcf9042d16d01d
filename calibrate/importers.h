// Importers for the real recordings' own formats (../shared/data/handeye) into a Recording (grasp-recording/1).
//   ROS camera_info YAML (image_width/height, camera_matrix.data, distortion_coefficients.data, plumb_bob)
//   OpenCV camera YAML/XML/JSON (as cv::FileStorage writes them: camera_matrix, distortion_coefficients, image_width,
//   image_height), read by the project's own parser (OpenCV 4.6's YAML parser can loop forever on a damaged file)
//   ViSP camera XML (px, py, u0, v0, kud) and pose YAML (data: [tx, ty, tz (m), theta-u (rad)])
//   koide3/st_handeye_graph: NNN_pose.csv or NNN.csv (4x4 hand pose in the base frame, metres) + NNN_image.jpg
// Every importer throws InputError naming the file (and line) it cannot read.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include <grasp/calibrate/recording.h>

namespace grasp::calibrate {

CameraFile ReadRosCameraInfo(const std::filesystem::path& yaml);
CameraFile ReadOpenCvCamera(const std::filesystem::path& file);
CameraFile ReadVispCamera(const std::filesystem::path& xml);
// [tx ty tz thetaux thetauy thetauz] -> the transform it describes (ViSP's vpPoseVector).
Eigen::Isometry3d ReadVispPose(const std::filesystem::path& yaml);
// A 4x4 matrix written as 4 lines of 4 numbers (spaces or commas).
Eigen::Isometry3d ReadMatrixText(const std::filesystem::path& file);
// The same readers for a file's text already read, `where` naming it in errors; the readers above read through them.
CameraFile RosCameraInfoFromText(const std::string& text, const std::string& where);
CameraFile OpenCvCameraFromText(const std::string& text, const std::string& where);
CameraFile VispCameraFromText(const std::string& text, const std::string& where);
Eigen::Isometry3d VispPoseFromText(const std::string& text, const std::string& where);
Eigen::Isometry3d MatrixFromText(const std::string& text, const std::string& where);

// koide3's layout: every NNN_pose.csv (or NNN.csv) with its NNN_image.jpg in `dir`, eye-in-hand.
Recording ImportKoide(const std::filesystem::path& dir, const CameraFile& camera, const MarkerSpec& marker);
// ViSP's layout: franka_pose_rPe_N.yaml with franka_image-N.png, `setup` eye_in_hand or eye_to_hand.
Recording ImportVisp(const std::filesystem::path& dir, const CameraFile& camera, const MarkerSpec& marker,
                     HandEyeSetup setup);

// Open3DV's layout (EyeInHand_calibration): posN.bmp images (decompress the .gz files first), posN.txt poses
// (Rx, Ry, Rz in degrees, extrinsic x-y-z, then X, Y, Z in millimetres: base_from_flange = T · Rz Ry Rx) and
// param.txt intrinsics (fx 0 cx 0 fy cy 0 0 1 k1 k2 p1 p2 k3; of a stereo pair, the first camera). The image size
// is read from the first image.
Recording ImportOpen3dv(const std::filesystem::path& dir, const MarkerSpec& marker, HandEyeSetup setup);
CameraFile ReadOpen3dvParams(const std::filesystem::path& param_txt, int width, int height);
Eigen::Isometry3d ReadOpen3dvPose(const std::filesystem::path& pose_txt);
CameraFile Open3dvParamsFromText(const std::string& text, const std::string& where, int width, int height);
Eigen::Isometry3d Open3dvPoseFromText(const std::string& text, const std::string& where);

// One call for `grasp calibrate import`: a recording in another tool's layout, its image paths made absolute so the
// written recording can live anywhere.
enum class RecordingLayout { kKoide, kVisp, kOpen3dv };
RecordingLayout RecordingLayoutFromString(const std::string& s, const std::string& where);  // koide|visp|open3dv
// The camera files read: ROS camera_info YAML, OpenCV FileStorage (YAML, XML or JSON), ViSP's XML, and the toolkit's
// own intrinsics JSON (core/camera.h, no distortion).
enum class CameraFileFormat { kRos, kOpenCv, kVisp, kJson };
CameraFileFormat CameraFileFormatFromString(const std::string& s, const std::string& where);  // ros|opencv|visp|json
// From the file's extension: .json the toolkit's, .yaml/.yml ROS, .xml ViSP, anything else OpenCV's.
CameraFileFormat CameraFileFormatOf(const std::filesystem::path& file);
CameraFile ReadCamera(const std::filesystem::path& file, CameraFileFormat format);
// The same with the format as text (CameraFileFormatFromString, errors naming `format_option`), or from the
// extension when `format` is empty.
CameraFile ReadCamera(const std::filesystem::path& file, const std::string& format, const std::string& format_option);

struct ImportOptions {
  RecordingLayout layout = RecordingLayout::kKoide;
  std::filesystem::path dir;                    // the recording's folder
  std::optional<std::filesystem::path> camera;  // intrinsics file: required for koide and visp (open3dv has its own)
  CameraFileFormat camera_format = CameraFileFormat::kRos;
  MarkerSpec marker;
  HandEyeSetup setup = HandEyeSetup::kEyeInHand;  // visp and open3dv (koide is eye-in-hand)
};
// Throws InputError naming the "camera" option when a layout that needs it has none, or the file it cannot read.
Recording ImportRecording(const ImportOptions& options);

// Every view's image path made absolute (resolved against the recording's folder).
void MakeImagePathsAbsolute(Recording* r);

}  // namespace grasp::calibrate
