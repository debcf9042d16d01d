// The JSON of `grasp bench detect --rgb …` (format grasp-bench-detection/1): the keys are DetectionBenchResult's
// (bench_detection.h), times in milliseconds; docs/detection.md lists them.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/bench/bench_detection.h>

namespace grasp::bench {

nlohmann::json ToJson(const DetectionBenchResult& r, const DetectionBenchOptions& options);

}  // namespace grasp::bench
