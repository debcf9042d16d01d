// Synthetic tabletop RGB-D scenes with exact geometry and grasp labels derived from it.
//
// Frames: the table frame has z up and the table surface at z = 0 (metres). The camera frame is OpenCV's (x right,
// y down, z forward). `table_from_camera` maps camera coordinates into the table frame.
//
// Objects are unions of primitives (boxes and cylinders) resting on the table. Each object lists the grasp
// families its shape allows for a parallel-jaw gripper approaching from above:
//   "parallel": the closing axis is fixed (normal to a pair of box faces, or across a lying cylinder) and the grasp
//               centre may slide along a segment (from center_from_m to center_to_m) without changing the grasp;
//   "revolute": an upright cylinder: the centre is fixed and any horizontal closing axis is the same grasp.
// A family is kept only where the object's width fits the gripper's opening and the jaws (finger width x plate size
// footprint, down to the grasp height) collide with nothing.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/core/gripper.h>
#include <grasp/detect/metric.h>

namespace grasp::sim {

struct Primitive {
  enum class Type { kBox, kCylinder } type = Type::kBox;
  Eigen::Isometry3d table_from_primitive = Eigen::Isometry3d::Identity();  // box centred, cylinder axis along z
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();                        // box: full extents along x, y, z
  double radius_m = 0, length_m = 0;                                       // cylinder
  bool Contains(const Eigen::Vector3d& p_in_table, double inflate_m = 0) const;
  // Ray (origin, unit direction) in the table frame; returns the hit distance or a negative number, and the outward
  // normal at the hit.
  double Intersect(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Eigen::Vector3d* normal) const;
};

struct GraspFamily {
  enum class Type { kParallel, kRevolute } type = Type::kParallel;
  Eigen::Vector3d center_from_m, center_to_m;  // parallel: the centre's segment; revolute: both the fixed centre
  Eigen::Vector3d closing_axis = Eigen::Vector3d::UnitX();  // parallel only (unit, horizontal)
  double width_m = 0;                                       // object's extent between the contacts
  double opening_m = 0;       // the labelled opening (width plus clearance, at most the gripper's maximum)
  double grasp_height_m = 0;  // height of the fingers' closing line above the table
  double top_height_m = 0;    // height of the object's top surface there
};

struct SynthObject {
  int object_id = 0;
  std::string kind;  // box, cylinder_upright, cylinder_lying, l_shape, pencil, wrench
  std::vector<Primitive> primitives;
  Eigen::Vector3d albedo = Eigen::Vector3d::Ones();  // RGB in [0, 1]
  std::vector<GraspFamily> families;
  bool graspable() const { return !families.empty(); }
};

struct SynthOptions {
  Intrinsics intrinsics = Intrinsics::RealSenseD435();
  double camera_height_min_m = 0.45, camera_height_max_m = 0.55;
  double camera_tilt_max_deg = 10.0;
  // When set, every scene is seen from this camera pose (a calibrated camera fixed above an arm's table) instead
  // of a random one; the objects are still placed around where its optical axis meets the table.
  std::optional<Eigen::Isometry3d> table_from_camera;
  int min_objects = 1, max_objects = 3;
  // An arm's table (the demo): object centres only in the annulus [r_min_m, r_max_m] about `centre` (the arm's
  // base axis, table frame), the whole footprint inside it. Unset: anywhere in view (what `grasp synth` does).
  struct Reach {
    Eigen::Vector2d centre = Eigen::Vector2d::Zero();
    double r_min_m = 0, r_max_m = 0;
  };
  std::optional<Reach> reach;
  // Re-draw an object the gripper cannot grasp anywhere (too wide for it), so every object can be picked.
  bool only_graspable_objects = false;
  GripperModel gripper;
  // Depth sensor model (D435-like): per-pixel noise sigma = a + b z^2, stereo shadows left of occluding edges for a
  // baseline of `stereo_baseline_m`, random dropouts.
  double depth_noise_a_m = 0.0004, depth_noise_b_per_m = 0.0025;
  double stereo_baseline_m = 0.050;
  double dropout_fraction = 0.004;
  // How depth is written: "tiff" (float32 metres, exact) or "png" (16-bit millimetres, the RealSense convention).
  std::string depth_format = "tiff";
  void Check() const;
};

struct SynthScene {
  std::string id;  // pcd5000, ...
  Eigen::Isometry3d table_from_camera = Eigen::Isometry3d::Identity();
  Intrinsics intrinsics;
  std::vector<SynthObject> objects;
  Eigen::Vector3d light_dir = Eigen::Vector3d::UnitZ();  // towards the light, table frame
  double ambient = 0.4, diffuse = 0.6;
  Eigen::Vector3d table_albedo = Eigen::Vector3d(0.7, 0.7, 0.7);
  uint64_t seed = 0;
};

struct RenderedScene {
  cv::Mat bgr;           // CV_8UC3
  cv::Mat depth_true_m;  // CV_32F z-depth, exact
  cv::Mat depth_m;       // CV_32F z-depth with sensor noise and holes (0)
  cv::Mat object_index;  // CV_32S: -1 table/background, else index into scene.objects
};

// Fills each object's grasp families from its primitives and the gripper (jaw collisions checked against every
// object in the list). Used by GenerateScene and by hand-built scenes in tests.
void ComputeGraspFamilies(std::vector<SynthObject>* objects, const GripperModel& g);

// True when both jaws, placed around `center` along `axis` (horizontal, table frame) for an opening `opening_m`,
// are free of every primitive from the grasp height up to just above `top_m`.
bool JawsFree(const std::vector<SynthObject>& objects, const Eigen::Vector3d& center, const Eigen::Vector3d& axis,
              double opening_m, double grasp_height_m, double top_m, const GripperModel& g);

// Samples a scene with at least one graspable object (throws if none after many tries).
SynthScene GenerateScene(const std::string& id, uint64_t seed, int first_object_id, const SynthOptions& opt);
RenderedScene RenderScene(const SynthScene& scene, const SynthOptions& opt);

// Labelled rectangles in pixels: positives sampled along each family, negatives that break them (turned by 90
// degrees, shifted off the object, or across an object wider than the gripper).
std::vector<LabelledGrasp> PositiveRects(const SynthScene& scene, const SynthOptions& opt, std::mt19937_64* rng);
std::vector<LabelledGrasp> NegativeRects(const SynthScene& scene, const SynthOptions& opt, std::mt19937_64* rng);

// The image rectangle of a 3-D grasp: centre at the object's top surface, opening along the closing axis.
GraspRect ProjectGrasp(const SynthScene& scene, const Eigen::Vector3d& center_in_table,
                       const Eigen::Vector3d& closing_axis_in_table, double opening_m, double plate_m);

struct SynthSummary {
  int scenes = 0, objects = 0, graspable_objects = 0, positives = 0, negatives = 0;
  // "12 objects (9 graspable), 40 positive and 81 negative rectangles".
  std::string Describe() const;
};
// Scene `index` of a dataset WriteSynthDataset(seed, first_id) writes (id pcd<first_id + index>), in memory: the
// scene, its images and its labelled rectangles.
struct SynthSample {
  SynthScene scene;
  RenderedScene rendered;
  std::vector<LabelledGrasp> positives, negatives;
};
SynthSample MakeSynthSample(int index, uint64_t seed, const SynthOptions& opt, int first_id = 5000);

// Writes `count` scenes in Cornell's layout into `out_dir` (ids from first_id, default 5000), plus scene.json,
// intrinsics.json and z.txt. Each scene's own seed derives from `seed` and its index, so scene i is the same
// whatever `count` is.
SynthSummary WriteSynthDataset(const std::filesystem::path& out_dir, int count, uint64_t seed, const SynthOptions& opt,
                               int first_id = 5000);

}  // namespace grasp::sim
