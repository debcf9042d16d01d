// What `grasp dataset` reports on a dataset: its counts, and per sample its rectangles and, when the images are
// checked, the share of valid depth (or, for an RGB-only view, of the frame that shows no image).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <grasp/detect/dataset.h>

namespace grasp::pipeline {

struct SampleReport {
  std::string id;
  int object_id = -1;
  size_t positives = 0, negatives = 0;
  std::optional<double> valid_depth_fraction;  // images checked, with depth
  std::optional<double> no_image_fraction;     // images checked, an RGB-only view
};

struct DatasetReport {
  std::vector<SampleReport> samples;
  std::vector<std::string> image_errors;  // images that could not be decoded or whose sizes disagree
  std::map<int, int> samples_per_object;  // object id (-1: none) -> samples
};

// Reads every sample's images when check_images is set (each failure an image_errors entry, the rest go on).
DatasetReport ReportDataset(const Dataset& ds, bool check_images);

}  // namespace grasp::pipeline
