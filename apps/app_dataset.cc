// The dataset helpers of apps/app_util.h, apart from the option helpers (app_util.cc), so that a verb that reads
// no dataset (grasp plan, in the small `grasp` of apps/main.cc) links none of the dataset and image code.
#include "apps/app_util.h"

#include <iostream>

namespace grasp::app {

void PrintWarnings(const std::vector<Warning>& warnings, size_t max_shown) {
  for (size_t i = 0; i < warnings.size() && i < max_shown; ++i)
    std::cerr << "warning: " << warnings[i].ToString() << "\n";
  if (warnings.size() > max_shown) std::cerr << "warning: ... and " << warnings.size() - max_shown << " more\n";
}

Dataset LoadDatasetVerbose(const std::filesystem::path& dir, bool quiet) {
  Dataset ds = LoadDataset(dir);
  if (!quiet) {
    PrintWarnings(ds.warnings);
    std::cerr << DescribeLoadedDataset(ds) << "\n";
  }
  return ds;
}

}  // namespace grasp::app
