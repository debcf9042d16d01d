// The JSON of a dataset's report (dataset_report_io.h).
#include <grasp/pipeline/dataset_report_io.h>

#include <nlohmann/json.hpp>

namespace grasp::pipeline {

nlohmann::json ToJson(const Dataset& ds, const DatasetReport& r) {
  nlohmann::json samples = nlohmann::json::array();
  for (const SampleReport& s : r.samples) {
    nlohmann::json j = {
        {"id", s.id}, {"object_id", s.object_id}, {"positives", s.positives}, {"negatives", s.negatives}};
    if (s.no_image_fraction) j["no_image_fraction"] = *s.no_image_fraction;
    if (s.valid_depth_fraction) j["valid_depth_fraction"] = *s.valid_depth_fraction;
    samples.push_back(j);
  }
  return {{"dataset", ds.root.string()},           {"format", ds.format},
          {"depth_kind", ToString(ds.depth_kind)}, {"rects_read", ds.rects_read},
          {"rects_skipped", ds.rects_skipped},     {"samples", samples},
          {"incomplete", ds.incomplete.size()}};
}

}  // namespace grasp::pipeline
