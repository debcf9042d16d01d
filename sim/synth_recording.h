// Synthetic hand-eye recordings with a known answer: a Dobot Magician (or a generic 6-DOF arm) moving a marker in
// front of a fixed camera (eye_to_hand), with the noise real sensors have: corner noise like a RealSense D435's
// (0.3 px), the arm's repeatability (0.2 mm, 0.05 degrees) in the poses it reports. Optionally rendered images
// (the target drawn and warped into the camera's view, blurred, with pixel noise), so that detection runs too.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <grasp/calibrate/recording.h>

namespace grasp::sim {

enum class SynthMotion {
  kDobot,      // a Dobot Magician: joints drawn within its limits, the flange only yaws (4-axis)
  kSixDof,     // a generic arm: the flange tilts up to `tilt_deg` about horizontal axes too
  kCollinear,  // degenerate: every pose on one straight line, the flange never turning
};

std::string ToString(SynthMotion m);  // "dobot" | "6dof" | "collinear"
SynthMotion SynthMotionFromString(const std::string& s, const std::string& where);

struct SynthRecordingOptions {
  SynthMotion motion = SynthMotion::kDobot;
  int num_poses = 20;
  double corner_noise_px = 0.3;
  double robot_noise_mm = 0.2;     // per axis, in the reported position
  double robot_noise_deg = 0.05;   // the reported r (Dobot) or each rotation axis (6-DOF)
  double tilt_deg = 30;            // 6-DOF: the flange's tilt range
  bool give_marker_height = true;  // write the true marker height on the flange into the facts
  calibrate::MarkerSpec marker = DefaultMarker();
  Intrinsics intrinsics = Intrinsics::RealSenseD435();
  kinematics::DobotGeometry dobot;
  // Rendering: when `image_dir` is set, images are written there (relative names in the recording) instead of
  // corner observations.
  std::filesystem::path image_dir;
  double image_noise_grey = 2.0;  // standard deviation of the pixel noise (grey levels)
  uint64_t seed = 0;

  static calibrate::MarkerSpec
  DefaultMarker();     // a 50 mm ChArUco board: 5 x 5 squares of 10 mm, 7 mm markers, DICT_4X4_50
  void Check() const;  // throws InputError
};

struct SynthRecording {
  calibrate::Recording recording;
  Eigen::Isometry3d base_from_camera = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d flange_from_marker = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Isometry3d> true_base_from_flange;
};

// Throws InputError when the poses cannot be found (a camera that cannot see the workspace).
SynthRecording MakeSynthRecording(const SynthRecordingOptions& options);

// Writes `s` to `path`; rendered images (named relative to `options.image_dir`) are referred to relative to the
// recording's folder, as recordings name their images.
void SaveSynthRecording(SynthRecording s, const SynthRecordingOptions& options, const std::filesystem::path& path);

// Renders the marker as the camera sees it (grey, 8-bit), given camera_from_marker: the target image warped by the
// plane's homography, a light blur (the optics) and Gaussian pixel noise. No distortion.
cv::Mat RenderMarkerView(const calibrate::MarkerSpec& spec, const Intrinsics& k,
                         const Eigen::Isometry3d& camera_from_marker, double noise_grey, uint64_t seed);
// The same from a target drawn once (RenderTarget), for many views.
cv::Mat RenderMarkerView(const calibrate::TargetImage& target, const Intrinsics& k,
                         const Eigen::Isometry3d& camera_from_marker, double noise_grey, uint64_t seed);
// The resolution targets are drawn at for rendering (pixels per metre).
constexpr double kTargetPxPerM = 20000.0;

}  // namespace grasp::sim
