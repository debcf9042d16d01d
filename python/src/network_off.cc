// A module built without the network (GRASP_WITH_TORCH=OFF): running the REM model raises grasp.NotBuiltError.
#include "python/src/bindings.h"
#include "python/src/convert.h"

namespace grasp::python {

pipeline::ModelDetectors NetworkDetectors() {
  return {false, [](const std::string& model, double, double*, int, std::string*) -> pipeline::FrameDetector {
            throw NotBuiltError("REM model " + model +
                                ": the detector network was not built (configured with GRASP_WITH_TORCH=OFF)");
          }};
}

bool NetworkBuilt() { return false; }

}  // namespace grasp::python
