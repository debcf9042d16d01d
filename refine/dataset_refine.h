// Refinement over a dataset: which intrinsics its depth is read through (the intrinsics policy), and refining a
// predictions file's grasps against each image's depth.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <grasp/core/camera.h>
#include <grasp/detect/dataset.h>
#include <grasp/detect/predictions.h>
#include <grasp/refine/refiner.h>

namespace grasp::refine {

// Range depth without intrinsics: read through the effective intrinsics that make the table planar (kTable), or
// through the nominal Kinect ones (kNominal).
enum class RangeModel { kTable, kNominal };
std::string ToString(RangeModel m);
// "table" or "nominal"; throws InputError naming range_model otherwise.
RangeModel RangeModelFromString(const std::string& s);

// How a dataset's intrinsics were found, as reported (bench refine-dataset's "intrinsics").
struct IntrinsicsSource {
  std::string source;  // the file, or words on the estimate or the nominal model
  // When estimated from the table's planarity: how many images were fitted and used, and the table's median
  // residual (mm) and fraction within 5 mm (median over the images) with the nominal and the estimated intrinsics.
  struct Estimate {
    size_t images_fitted = 0;
    int images_used = 0;
    double residual_mm_nominal = 0, residual_mm_estimated = 0;
    double within_5mm_nominal = 0, within_5mm_estimated = 0;
  };
  std::optional<Estimate> estimate;
};

struct DatasetIntrinsics {
  Intrinsics intrinsics;
  bool approximate = false;  // unless the intrinsics came with the data as z-depth
  IntrinsicsSource source;
  std::string note;  // for the user when the intrinsics were estimated or nominal (empty otherwise)
};

// The intrinsics for a dataset's depth: the given file (path, when not empty), else the dataset's intrinsics.json,
// else, for range depth (Cornell, whose intrinsics were never published), with RangeModel::kTable the effective
// intrinsics that make the table planar, estimated from up to eight of its images (depth_geometry.h), or with
// kNominal (and for any other depth) the nominal Kinect intrinsics.
DatasetIntrinsics ChooseDatasetIntrinsics(const Dataset& ds, const std::filesystem::path& path, RangeModel model);

struct RefineCounts {
  size_t grasps = 0;
  size_t force_closure = 0;
};

// The record of a refinement (approximate: the scene's geometry was approximate).
Grasp3DRecord RecordOf(const RefinedGrasp& g, bool approximate);
// The record of a grasp that could not be refined because its image's depth was unusable (`why`).
Grasp3DRecord UnusableDepthRecord(const std::string& why);
// Writes a refinement into a grasp of a predictions file: its rectangle becomes the refined one (keeping the input's
// score); its input, grasp3d and refine_report are set.
void StoreRefinement(const RefinedGrasp& r, bool approximate, PredictedGrasp* g);

// Refines every grasp of one image's predictions in place (StoreRefinement); returns the refined
// rectangles and adds to *counts.
std::vector<GraspRect> RefineImagePredictions(const PreparedScene& scene, ImagePredictions* im,
                                              const RefineOptions& opt, RefineCounts* counts);

struct DatasetRefineOptions {
  std::filesystem::path intrinsics;   // empty: the dataset's, else as ChooseDatasetIntrinsics with kTable
  std::filesystem::path overlay_dir;  // empty: no overlays
};

struct DatasetRefineResult {
  RefineCounts counts;
  DatasetIntrinsics intrinsics;
  std::vector<std::string> warnings;  // images whose depth was unusable (their grasps are marked, not refined)
};

// Refines the predictions of every image against the dataset's depth. Throws InputError for an image the dataset
// does not have.
DatasetRefineResult RefineDatasetPredictions(const Dataset& ds, const RefineOptions& opt,
                                             const DatasetRefineOptions& dopt, Predictions* p);

}  // namespace grasp::refine
