#include <grasp/bench/bench_detection_io.h>

namespace grasp::bench {

nlohmann::json ToJson(const DetectionBenchResult& r, const DetectionBenchOptions& options) {
  return {{"format", "grasp-bench-detection/1"},
          {"frame", r.frame},
          {"width", r.width},
          {"height", r.height},
          {"runs", options.runs},
          {"camera_factor", r.camera_factor},
          {"pyramid_levels", r.pyramid_levels},
          {"forward_camera_ms", r.forward_camera_ms},
          {"whole_camera_ms", r.whole_camera_ms},
          {"forward_native_ms", r.forward_native_ms},
          {"whole_no_camera_ms", r.whole_no_camera_ms},
          {"ratio_camera", r.ratio_camera},
          {"ratio_no_camera", r.ratio_no_camera},
          {"peak_resident_mb", r.peak_resident_kb / 1024.0}};
}

}  // namespace grasp::bench
