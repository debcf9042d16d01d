// The JSON of `grasp bench refine` and `grasp bench refine-dataset` (bench_refine_io.h).
#include <grasp/bench/bench_refine_io.h>

#include <algorithm>
#include <cmath>

#include <nlohmann/json.hpp>

#include <grasp/core/gripper_io.h>
#include <grasp/core/math.h>
#include <grasp/refine/dataset_refine_io.h>

namespace grasp::bench {

namespace {

nlohmann::json StatsJson(const MethodStats& m) {
  const int n = m.candidates;
  return {{"center_err_px_median", Median(m.center_px)},
          {"angle_err_deg_median", Median(m.angle_deg)},
          {"width_err_mm_median", Median(m.width_mm)},
          {"width_bias_mm_median", Median(m.width_signed_mm)},
          {"force_closure_before", n ? static_cast<double>(m.force_closure_before) / n : 0.0},
          {"force_closure_after", n ? static_cast<double>(m.force_closure_after) / n : 0.0},
          {"ms_per_candidate_median", Median(m.ms)},
          {"ms_per_image_median", Median(m.ms_image)},
          {"candidates", n}};
}

}  // namespace

nlohmann::json ToJson(const BenchRefineResult& r) {
  nlohmann::json j = {{"format", "grasp-bench-refine/1"},
                      {"scenes", r.options.scenes},
                      {"seed", r.options.seed},
                      {"perturbation", {{"center_px", 6}, {"angle_deg", 12}, {"opening_frac", 0.2}}},
                      {"refiner", StatsJson(r.refiner)},
                      {"baseline", StatsJson(r.baseline)}};
  j["speedup_per_candidate"] = Median(r.baseline.ms) / Median(r.refiner.ms);
  const CheckAgreement& a = r.dexnet_check;
  j["dexnet_check"] = {{"grasps", a.grasps},
                       {"agree", a.agree},
                       {"agreement", a.grasps ? static_cast<double>(a.agree) / a.grasps : 0.0},
                       {"antipodal_metric", a.antipodal_metric},
                       {"antipodal_pixels", a.antipodal_pixels}};
  return j;
}

nlohmann::json ToJson(const BenchRefineDatasetResult& r) {
  const int n = r.rectangles;
  const auto frac = [n](int k) { return n ? static_cast<double>(k) / n : 0.0; };
  // The 90th percentile as the element at floor(0.9 (n - 1)) of the sorted values (no interpolation).
  const auto p90 = [](std::vector<double> v) {
    if (v.empty()) return std::nan("");
    std::sort(v.begin(), v.end());
    return v[static_cast<size_t>(0.9 * (v.size() - 1))];
  };
  return {{"format", "grasp-bench-refine-dataset/1"},
          {"dataset", r.dataset},
          {"approximate_geometry", r.intrinsics.approximate},
          {"intrinsics", refine::ToJson(r.intrinsics)},
          {"gripper", ToJson(r.gripper)},
          {"rectangles", n},
          {"skipped_unusable_depth", r.skipped_unusable_depth},
          {"force_closure_before", frac(r.force_closure_before)},
          {"force_closure_after", frac(r.force_closure_after)},
          {"refined_fraction", frac(r.refined)},
          {"move_px_median", Median(r.move_px)},
          {"move_px_p90", p90(r.move_px)},
          {"move_deg_median", Median(r.move_deg)},
          {"move_deg_p90", p90(r.move_deg)},
          {"metric_0.25_before", frac(r.metric_before)},
          {"metric_0.25_after", frac(r.metric_after)}};
}

}  // namespace grasp::bench
