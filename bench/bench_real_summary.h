// `grasp bench real`'s summary for people (bench_real.h's result as text): per frame, the table fit, the scale, the
// refined grasps in force closure, the top-1 against the masks, the stability and the times; the objects found on
// the table; per object with a pose, what its grasps achieved. The JSON is bench_real_io.h's.
#pragma once

#include <string>

#include <grasp/bench/bench_real.h>

namespace grasp::bench {

// The lines of every frame, each ending in a newline (a frame that could not be used: "<id> error: <why>").
std::string FormatRealBenchFrames(const RealBenchResult& r);

}  // namespace grasp::bench
