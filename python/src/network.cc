// The REM network's detectors (detect/net/inference.h: torch stays inside detect_net).
#include "python/src/bindings.h"
#include <grasp/detect/net/inference.h>

namespace grasp::python {

pipeline::ModelDetectors NetworkDetectors() {
  return {true,
          [](const std::string& model, double threshold, double* px_per_m, int max_candidates, std::string* note) {
            return net::FrameDetectorFromModel(model, threshold, max_candidates, px_per_m, note);
          }};
}

bool NetworkBuilt() { return true; }

}  // namespace grasp::python
