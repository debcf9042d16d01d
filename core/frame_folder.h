// A folder of RGB-D frames as cameras' tools write them, found by name:
//   a depth image is a file whose name contains "depth" (.png 16-bit, .tif/.tiff, .npy), anywhere below the folder;
//   its colour image the same name with "depth" replaced by "color" (.png or .jpg), its object mask the same name
//   with "depth" replaced by "segmask" (.png), each optional;
//   its camera file the one given, else the nearest `intrinsics.json` in its folder or above (up to the root
//   given), else `intrinsics_camera-N.json` there for a frame whose name holds "-N." (two cameras, one folder).
// Names holding "heightmap" are skipped: an orthographic height map is not a camera frame.
// Covers RealSense/ROS dumps (000001-depth.png), Dex-Net (depth_0.npy, segmask_0.png), GraspNet (depth.png) and
// ARC (input-0.depth.png) layouts.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/core/camera_file.h>

namespace grasp {

struct FramePaths {
  std::string id;  // the depth file's path below the root, without its extension ("clutter/depth_0")
  std::filesystem::path depth, color, mask, camera;  // color and mask empty when absent
};

// Frames found below `root`, sorted by id. Throws InputError naming the folder when it holds no depth image, or a
// frame whose camera file cannot be found (naming the frame and where it was looked for).
std::vector<FramePaths> FindFrames(const std::filesystem::path& root,
                                   const std::optional<std::filesystem::path>& camera = std::nullopt);

struct Frame {
  FramePaths paths;
  CameraFile camera;
  DepthFrame depth;
  cv::Mat bgr;   // CV_8UC3, undistorted like the depth; empty without a colour image
  cv::Mat mask;  // CV_8U object labels (0 = none); empty without a mask
};
// Reads one frame: the camera file, the depth through it (ReadDepthFrame), the colour and mask images, each
// checked against the camera's size. Throws InputError naming the file.
Frame LoadFrame(const FramePaths& paths);

}  // namespace grasp
