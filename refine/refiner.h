// The grasp refiner: a candidate rectangle in, a refined rectangle and a 3-D grasp with its quality out.
//
//   1. Per image (PrepareScene): z-depth, holes filled, the table plane, the orthographic height map and the
//      object outline's signed distance field (height_map.h).
//   2. Per candidate (Refine): the rectangle lifted onto the table (centre, closing axis, half opening); an NLopt
//      global step, bounded and derivative-free (DIRECT-L), over the centre and angle within the input's
//      uncertainty, each point's opening the one that just clears the object along its closing line; a
//      Ceres local solve of the residuals in residuals.h from the best point found; a report; the 3-D grasp.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <grasp/core/camera.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/grasp_record.h>
#include <grasp/core/gripper.h>
#include <grasp/core/image_io.h>
#include <grasp/refine/grasp_set.h>
#include <grasp/refine/height_map.h>

namespace grasp::refine {

struct RefineOptions {
  GripperModel gripper;
  double friction_mu = 0.5;
  // The input's uncertainty (a detector's typical errors): centre in pixels, angle in degrees, opening as a fraction.
  double sigma_center_px = 6.0;
  double sigma_angle_deg = 12.0;
  double sigma_opening_frac = 0.2;
  double global_box_sigmas = 2.5;  // the global step searches +- this many sigmas
  int global_evaluations = 100;    // 0 disables the global step
  int max_iterations = 50;
  int edge_samples = 11;
  // The contact normal is measured over a window along the jaw longer than the plate: a face's direction is a
  // property of the whole face, and an outline sampled by pixels needs the length to average its staircase.
  double normal_window_m = 0.045;
  int normal_samples = 13;
  // After the local solve, a grasp in force closure is moved to the middle of the stretch of its face along which
  // it stays in force closure (refiner.cc, CentreAlongFace), looking at most face_reach_m each way.
  bool centre_along_face = true;
  double face_reach_m = 0.1;
  // When the local solve ends outside force closure, it starts again from the global step's next-best points (each
  // at least half a sigma in centre or angle from the starts tried), at most this many times; the first that ends
  // in force closure is kept. 0: one start only.
  int restarts = 3;
  // The grasp set (grasp_set.h): the candidate goes to the best grasp of its object's dense set near it, polished by
  // the local solve; the global step, restarts and centring run only where the set has no grasp near the candidate.
  // false: the ablation (every candidate through the global step and the local solve).
  bool grasp_set = true;
  GraspSetOptions set;
  HeightMapOptions height_map;
  TablePlaneOptions table;
  void Check() const;
};

// Everything per image that the candidates share.
struct PreparedScene {
  Intrinsics intrinsics;
  DepthKind depth_kind = DepthKind::kZ;
  cv::Mat z_filled;  // CV_32F z-depth, holes filled
  cv::Mat height_m;  // CV_32F height of each pixel's point above the table
  TablePlaneResult table;
  std::unique_ptr<HeightMap> map;
  std::shared_ptr<GraspSet> grasp_set = std::make_shared<GraspSet>();  // built lazily, shared by copies
  bool approximate = false;  // range depth without its own intrinsics (Cornell): metric results are approximate
  struct Timings {           // wall-clock milliseconds of each stage of PrepareScene
    double z_depth_ms = 0, fill_ms = 0, table_ms = 0, height_map_ms = 0, heights_ms = 0;
  } timings;
};

// Throws InputError for an unusable depth image (no valid pixel, no table plane, size not matching K).
PreparedScene PrepareScene(const cv::Mat& depth_m, DepthKind kind, const Intrinsics& K, const RefineOptions& opt,
                           bool approximate_intrinsics = false);

// The report, the 3-D grasp and its quality are the predictions format's values (detect/grasp_record.h).
using ::grasp::Grasp3D;
using ::grasp::GraspQuality;
using ::grasp::RefineReport;
using ::grasp::ResidualShare;

struct RefinedGrasp {
  GraspRect rect;  // refined rectangle in the original image's pixels
  Grasp3D grasp3d;
  GraspQuality quality;
  RefineReport report;
  double table_params[4] = {0, 0, 0, 0};  // (X, Y, phi, s) in the height map's table frame
};

// Lifts an image rectangle onto the table: (X, Y, phi, s0) with s0 half the rectangle's opening. The centre's ray is
// met at the height of the tallest surface inside the rectangle (an object's top, where the jaws close around it),
// not at the surface the centre pixel happens to see: a tall object seen obliquely is far from the table point
// behind it.
std::optional<std::array<double, 4>> LiftRect(const PreparedScene& scene, const GraspRect& rect);

RefinedGrasp Refine(const PreparedScene& scene, const GraspRect& input, const RefineOptions& opt);
// The input as it stands, measured without optimising: the jaws close along its line onto the object's extent
// there. Its quality and verdict are what "before refinement" means in reports.
RefinedGrasp MeasureInput(const PreparedScene& scene, const GraspRect& input, const RefineOptions& opt);

// Quality of a table-frame grasp (X, Y, phi, s) on the scene's height map (used for reporting and by the bench).
GraspQuality EvaluateGrasp(const PreparedScene& scene, const double* x, const RefineOptions& opt);
// The object's extent along the closing line through (X, Y) at angle phi, found by marching in from the open jaws;
// nullopt when the line meets no object.
std::optional<std::pair<double, double>> ObjectExtent(const HeightMap& map, double X, double Y, double phi,
                                                      double reach_m);

}  // namespace grasp::refine
