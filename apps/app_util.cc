#include "apps/app_util.h"

#include <cstdlib>
#include <fstream>
#include <sstream>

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
    std::cerr << ds.root.string() << ": " << ds.samples.size() << " complete samples (" << ds.incomplete.size()
              << " incomplete), " << ds.rects_read << " rectangles read, " << ds.rects_skipped
              << " skipped; depth kind " << ToString(ds.depth_kind) << "\n";
  }
  return ds;
}

long PeakResidentKb() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmHWM:", 0) == 0) {
      std::istringstream v(line.substr(6));
      long kb = 0;
      v >> kb;
      return kb;
    }
  return 0;
}

std::filesystem::path ShippedDataDir() {
  if (const char* env = std::getenv("GRASP_DATA_DIR")) return env;
  return GRASP_SOURCE_DATA_DIR;
}

}  // namespace grasp::app
