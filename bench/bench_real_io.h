// The JSON of `grasp bench real` (format grasp-bench-real/1): per frame its measures (bench_real.h), and "total"
// over the frames. The keys are listed in docs/cameras.md.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/bench/bench_real.h>

namespace grasp::bench {

nlohmann::json ToJson(const RealBenchResult& r, const RealBenchOptions& options);

}  // namespace grasp::bench
