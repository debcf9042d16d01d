// `grasp bench detect`'s measuring and its JSON report (bench.h's options): the networks timed at batch 1, each
// measurement and paired ratio written into the report as it is taken.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/detect/net/bench.h>

namespace grasp::net {

// The report: {"input": {size, batch}, "threads", "runs", "full_rem", "full_plain", "rem_over_plain_paired",
// "shipped" (with "model", or null numbers and a "note" when there is no model file),
// "shipped_rem_over_plain_paired" (REM models), "sweep" (when asked), "rem_over_plain"}; each measurement
// {latency_ms_median, gflop, gflops_per_s, parameters, width, rem, rem_channels}, each paired ratio
// {median, p10, p90, mad, pairs}.
nlohmann::json BenchDetect(const BenchDetectOptions& opt);

}  // namespace grasp::net
