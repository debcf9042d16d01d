// Grasp datasets: Cornell's original folder layout (also used by our synthetic scenes) and Jacquard.
//
// Cornell layout, searched recursively under the dataset folder:
//   pcdXXXXr.png      colour image
//   pcdXXXXd.tiff     float32 depth in metres (or pcdXXXXd.png, 16-bit millimetres)
//   pcdXXXX.txt       the original point cloud (PCD v0.7 ASCII, x y z rgb index in mm), projected to a range image
//                     when no depth image is present
//   pcdXXXXcpos.txt   positive rectangles, pcdXXXXcneg.txt negative ones: four "x y" lines per rectangle
//   z.txt             (in the folder or its parent) one line per labelled rectangle: imageId objectId description
//                     backgroundId; gives each image's object id for object-wise splits
//   scene.json        (synthetic scenes only) declares the depth kind and exact geometry
// Cornell's own depth is a per-pixel Euclidean range (see DepthKind), the synthetic scenes' is z-depth.
//
// Jacquard layout: <object>/<n>_<object>_RGB.png, <n>_<object>_perfect_depth.tiff, <n>_<object>_grasps.txt with
// lines "x;y;theta;w;h", theta in degrees measured clockwise as seen on screen (towards +y with y down); it is
// converted to our counter-clockwise convention as theta = -theta_jacquard (mod 180 degrees), which is how GG-CNN's
// Jacquard loader reads it too. w is the opening, h the jaw size.
//
// Bad label rows (NaN, garbage, a truncated last rectangle, a degenerate rectangle) are skipped, counted and
// reported as Warnings naming the file and line; a missing depth image marks the sample incomplete with a warning.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "detect/image_io.h"
#include "detect/io_util.h"
#include "detect/metric.h"

namespace grasp {

struct Sample {
  std::string id;  // "pcd0100" for Cornell, "0_<object>" for Jacquard
  std::filesystem::path rgb_path, depth_path, cloud_path, pos_path, neg_path;
  std::vector<LabelledGrasp> positives, negatives;
  int object_id = -1;  // -1 when unknown
  bool has_rgb() const { return !rgb_path.empty(); }
  bool has_depth() const { return !depth_path.empty() || !cloud_path.empty(); }
  // Complete: colour, depth and at least one positive rectangle.
  bool complete() const { return has_rgb() && has_depth() && !positives.empty(); }
};

struct Dataset {
  std::string format;  // "cornell" or "jacquard"
  std::filesystem::path root;
  DepthKind depth_kind = DepthKind::kUnknown;
  std::vector<Sample> samples;  // complete samples, sorted by id
  std::vector<Sample> incomplete;
  std::vector<Warning> warnings;
  int rects_read = 0, rects_skipped = 0;

  const Sample* Find(const std::string& id) const;
};

struct RectFileResult {
  std::vector<LabelledGrasp> rects;
  int skipped = 0;
  std::vector<Warning> warnings;
};

// Parses one Cornell rectangle file. Never throws for bad content: bad rectangles are skipped and reported.
// Throws InputError only when the file cannot be opened.
RectFileResult ReadCornellRectFile(const std::filesystem::path& path);
// Writes rectangles in Cornell's format (four "x y" lines each) atomically.
void WriteCornellRectFile(const std::filesystem::path& path, const std::vector<LabelledGrasp>& rects);

// Parses z.txt into image number -> object id. Bad lines are reported; an image listed with two different objects
// is an error (InputError) since it would break object-wise splits.
std::map<int, int> ReadCornellObjectIds(const std::filesystem::path& path, std::vector<Warning>* warnings);

struct CornellOptions {
  std::optional<std::filesystem::path> object_ids_path;  // default: z.txt in the folder, else in its parent
  std::optional<DepthKind> depth_kind;                   // default: scene.json's, else kRange (Cornell)
};
// Loads a folder in Cornell's layout. Throws InputError when the folder does not exist or holds no sample.
Dataset LoadCornell(const std::filesystem::path& dir, const CornellOptions& opt = {});

// Projects a Cornell point cloud (PCD ASCII, x y z in mm, the last column the pixel index) into a range image in
// metres (width x height, holes 0). Throws InputError naming the file and line on malformed content.
cv::Mat ReadCornellPointCloudAsRange(const std::filesystem::path& path, int width = 640, int height = 480);

// The sample's depth in metres (depth image, or the projected point cloud); throws InputError naming the file.
cv::Mat LoadSampleDepth(const Sample& s);

// Parses one Jacquard grasp file.
RectFileResult ReadJacquardGraspFile(const std::filesystem::path& path);
// Loads a Jacquard folder. Depth kind: z (Jacquard renders depth from a simulated camera).
Dataset LoadJacquard(const std::filesystem::path& dir);

// Loads either format, deciding by the files present.
Dataset LoadDataset(const std::filesystem::path& dir);

}  // namespace grasp
