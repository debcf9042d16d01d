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
// Cornell supplement layout (Chu et al.'s preprocessed views; see ../shared/data/SOURCES.md):
//   images/pcdXXXXr_preprocessed_K.png       224x224 RGB view K of Cornell image XXXX (no depth)
//   annotations/pcdXXXXr_preprocessed_K.txt  lines "cls x_min y_min x_max y_max" in the view's pixels
// Each line is one Cornell rectangle: centre = the box's centre, w = x_max - x_min (the closing edge, vertex 1 -> 2),
// h = y_max - y_min (a plate), theta = ((cls - 1) * 10 deg - 90 deg) mod 180 deg in our sense, cls 1...19. The box is
// the rectangle turned back by theta, not its extent. A cls outside 1...19 (or not an integer), a non-finite or
// unparsable value, a wrong number of values or an inverted (or empty) box is an InputError naming the file and
// line: these files are machine-written, so a bad line means a broken file, not a labelling slip. An empty file is
// reported as a warning and its view is incomplete. Sample ids are "pcdXXXX_vK"; object ids come from Cornell's
// z.txt (in the folder, its parent, or ../cornell/ beside it). Views are at 0.70 of the original frame's pixel
// scale (`Sample::pixel_scale`); the exactly-black region connected to a view's border is the fill outside the
// turned frame: "no image there" (NoImageMask). The views have no depth: their samples are `rgb_only` and
// LoadSampleDepth gives them an all-zero ("no measurement") depth image.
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

#include <grasp/core/image_io.h>
#include <grasp/core/io_util.h>
#include <grasp/detect/metric.h>

namespace grasp {

struct Sample {
  std::string id;  // "pcd0100" for Cornell, "0_<object>" for Jacquard
  std::filesystem::path rgb_path, depth_path, cloud_path, pos_path, neg_path;
  std::vector<LabelledGrasp> positives, negatives;
  int object_id = -1;        // -1 when unknown
  int image_number = -1;     // Cornell's image id (XXXX of pcdXXXX) when known, else -1
  bool rgb_only = false;     // a dataset kind without depth (the Cornell supplement)
  double pixel_scale = 1.0;  // pixels of this image per pixel of the original camera frame (supplement: 0.70)
  bool has_rgb() const { return !rgb_path.empty(); }
  bool has_depth() const { return !depth_path.empty() || !cloud_path.empty(); }
  // Complete: colour, depth (unless the kind has none) and at least one positive rectangle.
  bool complete() const { return has_rgb() && (has_depth() || rgb_only) && !positives.empty(); }
};

struct Dataset {
  std::string format;  // "cornell", "cornell_supplement" or "jacquard"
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
// The same for a file's text already read (`file` names it in warnings); ReadCornellRectFile reads through it.
RectFileResult CornellRectsFromText(const std::string& text, const std::string& file);
// Writes rectangles in Cornell's format (four "x y" lines each) atomically.
void WriteCornellRectFile(const std::filesystem::path& path, const std::vector<LabelledGrasp>& rects);

// A copy of a Cornell-layout dataset (format "cornell") with every frame resized by `factor` (colour by area
// averaging when shrinking, linearly when enlarging; depth by nearest neighbour, so that no depth between an object
// and the table is invented) and every rectangle's corners (positive and negative) scaled alike, written to `out`
// in Cornell's layout (the same ids, depth as float TIFF) with a z.txt of the samples' object ids: the frames a
// camera with `factor` times the focal length would give, for scale studies. Returns the samples written. Throws
// InputError for another format or a factor outside [0.1, 10], OutputError naming a file that cannot be written.
int WriteResizedDataset(const Dataset& ds, double factor, const std::filesystem::path& out);

// Parses z.txt into image number -> object id. Bad lines are reported; an image listed with two different objects
// is an error (InputError) since it would break object-wise splits.
std::map<int, int> ReadCornellObjectIds(const std::filesystem::path& path, std::vector<Warning>* warnings);
std::map<int, int> CornellObjectIdsFromText(const std::string& text, const std::string& file,
                                            std::vector<Warning>* warnings);

struct CornellOptions {
  std::optional<std::filesystem::path> object_ids_path;  // default: z.txt in the folder, else in its parent
  std::optional<DepthKind> depth_kind;                   // default: scene.json's, else kRange (Cornell)
};
// Loads a folder in Cornell's layout. Throws InputError when the folder does not exist or holds no sample.
Dataset LoadCornell(const std::filesystem::path& dir, const CornellOptions& opt = {});

// Projects a Cornell point cloud (PCD ASCII, x y z in mm, the last column the pixel index) into a range image in
// metres (width x height, holes 0). Throws InputError naming the file and line on malformed content.
cv::Mat ReadCornellPointCloudAsRange(const std::filesystem::path& path, int width = 640, int height = 480);
cv::Mat CornellPointCloudFromText(const std::string& text, const std::string& file, int width = 640, int height = 480);
// One point of a Cornell point cloud: its pixel (row-major index into the width x height image) and range in metres.
struct CloudPoint {
  long index;
  float range_m;
};
// The parse of CornellPointCloudFromText with every check it makes (each index a pixel of width x height, holes
// left out), without the image: what it fills.
std::vector<CloudPoint> CornellPointCloudPointsFromText(const std::string& text, const std::string& file,
                                                        int width = 640, int height = 480);

// The sample's depth in metres (depth image, or the projected point cloud); throws InputError naming the file.
cv::Mat LoadSampleDepth(const Sample& s);

// Parses one Jacquard grasp file.
RectFileResult ReadJacquardGraspFile(const std::filesystem::path& path);
RectFileResult JacquardGraspsFromText(const std::string& text, const std::string& file);
// Loads a Jacquard folder. Depth kind: z (Jacquard renders depth from a simulated camera).
Dataset LoadJacquard(const std::filesystem::path& dir);

// The Cornell supplement's pixel scale against the original frame (224 / 320).
inline constexpr double kSupplementPixelScale = 0.70;
// Parses one supplement annotation file (see above). Throws InputError naming file and line for a bad line; an
// empty file gives no rectangle and a warning.
RectFileResult ReadSupplementAnnotationFile(const std::filesystem::path& path);
RectFileResult SupplementAnnotationsFromText(const std::string& text, const std::string& file);
// Loads a folder in the supplement's layout. Throws InputError when it does not exist or holds no view.
Dataset LoadCornellSupplement(const std::filesystem::path& dir, const CornellOptions& opt = {});
// 255 where a view shows no image: the exactly-black (0, 0, 0) pixels 4-connected to the image border; 0 elsewhere.
cv::Mat NoImageMask(const cv::Mat& bgr);

// Loads any format, deciding by the files present.
Dataset LoadDataset(const std::filesystem::path& dir);
// The layouts a dataset folder may have; kAuto decides by the files. Written "auto", "cornell",
// "cornell_supplement", "jacquard" (DatasetKindFromString throws InputError naming the others).
enum class DatasetKind { kAuto, kCornell, kCornellSupplement, kJacquard };
std::string ToString(DatasetKind k);
DatasetKind DatasetKindFromString(const std::string& s);
// Loads a folder that must be of `kind`; throws InputError when it is not (naming the folder and the kind found).
Dataset LoadDatasetOfKind(const std::filesystem::path& dir, DatasetKind kind);

// One line on a loaded dataset (no newline): "ROOT: N complete samples (M incomplete), R rectangles read, S
// skipped; depth kind K".
std::string DescribeLoadedDataset(const Dataset& ds);
// `grasp dataset`'s summary, a line per count, each ending in a newline: the folder, its layout and depth kind,
// the complete and incomplete samples, the rectangles read and skipped, the warnings, the objects (the keys of
// `samples_per_object`, -1 for samples without an object id) and, with `images_checked`, how many decoded
// (`images_failed`: how many did not).
std::string FormatDatasetCounts(const Dataset& ds, const std::map<int, int>& samples_per_object,
                                bool images_checked = false, size_t images_failed = 0);

}  // namespace grasp
