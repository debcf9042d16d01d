// Calibration targets: their geometry, detection with OpenCV (aruco incl. ChArUco in OpenCV 4.6's cv::aruco API,
// chessboards, circle grids) and their pose in the camera.
//
// Marker frame (every kind): the board's plane is z = 0, z pointing into the board (away from a camera that sees
// its printed face), x along the board's columns and y along its rows as OpenCV numbers them:
//   chessboard (cols x rows inner corners, square s): corner id j*cols + i at (i s, j s, 0)
//   ChArUco (squares_x x squares_y squares): OpenCV's chessboard corners, id (y-1)(squares_x-1) + (x-1) at (x s, y s)
//   symmetric circle grid (cols x rows, spacing s): id j*cols + i at (i s, j s)
//   asymmetric circle grid (cols x rows, spacing s): id j*cols + i at ((2 i + j mod 2) s, j s)
//   single ArUco / AprilTag marker (side L): ids 0..3 = its corners clockwise from the top-left at (-L/2, -L/2),
//     (L/2, -L/2), (L/2, L/2), (-L/2, L/2), marker frame at its centre.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/core/camera_file.h>

namespace grasp::calibrate {

enum class MarkerKind { kCharuco, kChessboard, kCirclesSymmetric, kCirclesAsymmetric, kAruco, kAprilTag };

struct MarkerSpec {
  MarkerKind kind = MarkerKind::kCharuco;
  int cols = 5;             // ChArUco: squares along x; chessboard/circles: inner corners / circles along x
  int rows = 5;             // ChArUco: squares along y; chessboard/circles: along y
  double square_m = 0.01;   // square side (chessboard, ChArUco), circle spacing (grids), marker side (single marker)
  double marker_m = 0.007;  // ChArUco: the ArUco marker's side inside a square
  std::string dictionary = "DICT_4X4_50";  // ChArUco/ArUco: OpenCV's predefined dictionary name
  int marker_id = -1;                      // single marker: the id to use (-1: the first one found)

  void Check(const std::string& where = "marker") const;  // throws InputError
  // Every corner the target has, by id, in the marker frame (metres).
  std::vector<int> CornerIds() const;
  Eigen::Vector3d CornerInMarker(int id) const;  // throws InputError for an id the target does not have
  int NumCorners() const;
};

std::string ToString(MarkerKind k);
MarkerKind MarkerKindFromString(const std::string& s, const std::string& where);
// Whether `name` is a dictionary OpenCV predefines ("DICT_4X4_50", ..., "DICT_APRILTAG_36h11").
bool IsMarkerDictionary(const std::string& name);
// The marker's JSON (ToJson, MarkerSpecFromJson) is in markers_io.h.

// Corners seen in one image: ids (see above) and pixels (distorted, as in the image).
struct CornerObservation {
  std::vector<int> ids;
  std::vector<Eigen::Vector2d> pixels;
  size_t size() const { return ids.size(); }
};

// The camera of detection and pose is the toolkit's one camera type, CameraFile (core/camera_file.h: intrinsics and
// OpenCV's plumb-bob distortion k1 k2 p1 p2 k3, with its K(), D() and distorted Project()).
// Removes distortion from a pixel: its normalised image point (x/z, y/z) (OpenCV's undistortPoints).
Eigen::Vector2d UndistortPixel(const CameraFile& camera, const Eigen::Vector2d& pixel);

// Detects the target in a grey or colour image. Returns the corners found (possibly none) with sub-pixel
// refinement; a chessboard or circle grid is all or nothing, a ChArUco board gives the corners whose neighbouring
// markers were found, a single marker its four corners.
CornerObservation DetectMarker(const cv::Mat& image, const MarkerSpec& spec, const CameraFile& camera);

// Marker pose in the camera from corners (OpenCV solvePnP, iterative, planar start); nullopt with fewer than 4
// corners or when the solve fails.
std::optional<Eigen::Isometry3d> EstimateCameraFromMarker(const CornerObservation& obs, const MarkerSpec& spec,
                                                          const CameraFile& camera);

// The marker's corners in the camera from a z-depth image (CV_32F metres, 0 = no measurement, same size and
// intrinsics as the colour image): each observed corner's pixel back-projected at the median depth of a small
// window around it; corners without valid depth are left out (ids say which came back).
struct CornerPoints3d {
  std::vector<int> ids;
  std::vector<Eigen::Vector3d> p_in_camera;
};
CornerPoints3d CornersFromDepth(const CornerObservation& obs, const cv::Mat& depth_m, const CameraFile& camera,
                                int window_px = 2);

// Renders the target's printed face as a grey image (white margin), with `px_per_m` pixels per metre, and the
// homography from marker coordinates (metres, z = 0) to that image's pixels.
struct TargetImage {
  cv::Mat image;
  Eigen::Matrix3d image_from_marker;
};
TargetImage RenderTarget(const MarkerSpec& spec, double px_per_m);

}  // namespace grasp::calibrate
