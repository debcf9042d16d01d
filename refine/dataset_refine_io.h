// The JSON of how a dataset's intrinsics were found (dataset_refine.h): the "intrinsics" entry of what
// `grasp bench refine-dataset` reports.
#pragma once

#include <nlohmann/json.hpp>

#include <grasp/refine/dataset_refine.h>

namespace grasp::refine {

// {"source", "fx", "fy", "cx", "cy"} and, when estimated, "images_fitted", "images_used",
// "table_residual_mm_median_{nominal,estimated}", "table_within_5mm_{nominal,estimated}".
nlohmann::json ToJson(const DatasetIntrinsics& d);

}  // namespace grasp::refine
