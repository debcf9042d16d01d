// The JSON of a dataset's intrinsics and how they were found (dataset_refine_io.h).
#include <grasp/refine/dataset_refine_io.h>

#include <nlohmann/json.hpp>

namespace grasp::refine {

nlohmann::json ToJson(const DatasetIntrinsics& d) {
  nlohmann::json j;
  j["source"] = d.source.source;
  if (const auto& e = d.source.estimate) {
    j["images_fitted"] = e->images_fitted;
    j["images_used"] = e->images_used;
    j["table_residual_mm_median_nominal"] = e->residual_mm_nominal;
    j["table_residual_mm_median_estimated"] = e->residual_mm_estimated;
    j["table_within_5mm_nominal"] = e->within_5mm_nominal;
    j["table_within_5mm_estimated"] = e->within_5mm_estimated;
  }
  j["fx"] = d.intrinsics.fx;
  j["fy"] = d.intrinsics.fy;
  j["cx"] = d.intrinsics.cx;
  j["cy"] = d.intrinsics.cy;
  return j;
}

}  // namespace grasp::refine
