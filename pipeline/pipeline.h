// The stages joined through typed values: predictions -> refined grasps (detect/predictions.h, typed grasp3d) -> arm targets
// (plan.h, targets.h), and the refinement benchmarks that run them against the simulator (bench_refine.h).
#pragma once

#include <grasp/pipeline/bench_refine.h>
#include <grasp/pipeline/dataset_report.h>
#include <grasp/pipeline/plan.h>
#include <grasp/pipeline/targets.h>
