// The refinement benchmarks behind `grasp bench refine` and `grasp bench refine-dataset`.
//
// BenchRefine: on synthetic scenes with exact geometry (sim/), each object's grasp families give a true grasp, a
// detector's errors are added (centre 6 px, angle 12 deg, opening 20 %, one sigma each), and the refiner and the
// Dex-Net 2.0 antipodal baseline (refine/antipodal_baseline.h) each improve it; both are judged by the exact-geometry
// judge (sim/grasp_truth.h): distance to the nearest true grasp, force closure, time.
// BenchRefineDataset: a dataset's labelled positive rectangles refined: force closure before and after, how far they
// moved, and how many still pass the rectangle metric against the labels.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <grasp/core/gripper.h>
#include <grasp/refine/dataset_refine.h>

namespace grasp::bench {

struct BenchRefineOptions {
  int scenes = 20;
  uint64_t seed = 0;              // of the scenes and of the perturbations
  bool debug = false;             // one line per candidate on stderr (the refiner's verdict against the exact judge)
  bool centre_along_face = true;  // the refiner's RefineOptions::centre_along_face (off: an ablation)
  int restarts = 3;               // the refiner's RefineOptions::restarts (0: an ablation)
  bool grasp_set = true;          // the refiner's RefineOptions::grasp_set (false: an ablation)
};

// One method's errors against the nearest true grasp, one entry per candidate.
struct MethodStats {
  std::vector<double> center_px, angle_deg, width_mm, width_signed_mm, ms;
  std::vector<double> ms_image;  // per-image preparation time
  int force_closure_before = 0, force_closure_after = 0, candidates = 0;
};

// The Dex-Net antipodal check (refine/antipodal_check.h) on every refined grasp, with its thresholds in the scene's
// units (the default) and in pixels (as until 2026-12-21): how often the two verdicts agree.
struct CheckAgreement {
  int grasps = 0, agree = 0;
  int antipodal_metric = 0, antipodal_pixels = 0;
};

struct BenchRefineResult {
  BenchRefineOptions options;
  MethodStats refiner, baseline;
  CheckAgreement dexnet_check;
};

BenchRefineResult BenchRefine(const BenchRefineOptions& opt);
// Its JSON (ToJson) is in bench_refine_io.h.

enum class OverlayBackground { kRgb, kHeight };
// "rgb" or "height"; throws InputError naming overlay_background otherwise.
OverlayBackground OverlayBackgroundFromString(const std::string& s);

struct BenchRefineDatasetOptions {
  GripperModel gripper;
  std::filesystem::path intrinsics;  // empty: the dataset's, else by range_model
  refine::RangeModel range_model = refine::RangeModel::kTable;
  std::filesystem::path overlay_dir;  // overlays of the first images where something was refined (empty: none)
  OverlayBackground overlay_background = OverlayBackground::kRgb;
  int overlays = 4;
};

struct BenchRefineDatasetResult {
  std::string dataset;  // as given
  refine::DatasetIntrinsics intrinsics;
  GripperModel gripper;
  int rectangles = 0, skipped_unusable_depth = 0;
  int force_closure_before = 0, force_closure_after = 0, refined = 0, metric_before = 0, metric_after = 0;
  std::vector<double> move_px, move_deg;  // of the refined ones
  std::vector<std::string> warnings;      // images whose depth was unusable
};

BenchRefineDatasetResult BenchRefineDataset(const Dataset& ds, const std::string& dataset_name,
                                            const BenchRefineDatasetOptions& opt);
// Its JSON (ToJson) is in bench_refine_io.h.

}  // namespace grasp::bench
