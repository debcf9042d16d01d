// The JSON of what `grasp dataset` reports on a dataset (dataset_report.h): its counts and every sample's.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/detect/dataset.h>
#include <grasp/pipeline/dataset_report.h>

namespace grasp::pipeline {

// {"dataset", "format" (the dataset's layout), "depth_kind", "rects_read", "rects_skipped", "samples": [{"id",
// "object_id", "positives", "negatives", "valid_depth_fraction" | "no_image_fraction"}], "incomplete"}
nlohmann::json ToJson(const Dataset& ds, const DatasetReport& r);

}  // namespace grasp::pipeline
