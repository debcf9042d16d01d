// The stages joined through typed values: predictions -> refined grasps (detect/predictions.h, typed grasp3d) -> arm targets
// (plan.h, targets.h), and the chains the commands share (detect_frame.h, demo.h); the benchmarks are in bench/.
#pragma once

#include <grasp/pipeline/dataset_report.h>
#include <grasp/pipeline/plan.h>
#include <grasp/pipeline/targets.h>
