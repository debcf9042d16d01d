// The JSON of `grasp bench calibrate` (its keys listed in bench_calibrate.h): every setting's ErrorSummary of ours
// and of OpenCV's methods, NaN statistics written as null.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/bench/bench_calibrate.h>

namespace grasp::bench {

nlohmann::json ToJson(const ErrorSummary& s);
nlohmann::json ToJson(const BenchCalibrateResult& r);

}  // namespace grasp::bench
