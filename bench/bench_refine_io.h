// The JSON of the refinement benchmarks (bench_refine.h): `grasp bench refine` (grasp-bench-refine/1) and
// `grasp bench refine-dataset` (grasp-bench-refine-dataset/1).
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/bench/bench_refine.h>

namespace grasp::bench {

// {"scenes", "seed", "perturbation", "refiner": {...}, "baseline": {...}, "speedup_per_candidate",
//  "dexnet_check": {"grasps", "agree", "agreement", "antipodal_metric", "antipodal_pixels"}}
nlohmann::json ToJson(const BenchRefineResult& r);
nlohmann::json ToJson(const BenchRefineDatasetResult& r);

}  // namespace grasp::bench
