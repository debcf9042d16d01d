// The whole detection against the network's forward pass, side by side on one real frame (`grasp bench detect
// --rgb … --depth … --camera …`): per run, interleaved, (1) the detector alone on the frame resized as the chain
// resizes it with the camera, (2) the whole chain with the camera (pipeline::DetectFrame: table plane, scale,
// objects, the order on them), (3) the detector alone on the frame as it comes, (4) the whole chain without the
// camera (the pyramid). Medians over the runs, the two ratios the detection issue bounds (whole / forward, with
// and without the camera) and the process's peak resident memory.
#pragma once

#include <string>

#include <opencv2/core.hpp>

#include <grasp/pipeline/detect_frame.h>

namespace grasp::bench {

struct DetectionBenchOptions {
  int runs = 20;       // timed runs of each of the four (at least 1)
  int warmup = 2;      // untimed runs of each first
  void Check() const;  // throws InputError naming the field
};

struct DetectionBenchResult {
  std::string frame;
  int width = 0, height = 0;
  double camera_factor = 1;                              // the resize the chain chose with the camera
  double pyramid_levels = 0;                             // levels searched without it
  double forward_camera_ms = 0, whole_camera_ms = 0;     // (1), (2): medians
  double forward_native_ms = 0, whole_no_camera_ms = 0;  // (3), (4)
  double ratio_camera = 0, ratio_no_camera = 0;          // (2) / (1), (4) / (3)
  long peak_resident_kb = 0;
};

DetectionBenchResult BenchDetection(const pipeline::FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                                    const pipeline::FrameCamera& camera, const pipeline::FrameDetectOptions& chain,
                                    const DetectionBenchOptions& opt, const std::string& frame_name);

}  // namespace grasp::bench
