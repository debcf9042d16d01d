#include <grasp/bench/bench_detection.h>

#include <chrono>
#include <functional>
#include <vector>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>
#include <grasp/pipeline/scaled_detection.h>

namespace grasp::bench {

void DetectionBenchOptions::Check() const {
  if (runs < 1) throw InputError("bench detect: runs must be at least 1");
  if (warmup < 0) throw InputError("bench detect: warmup must not be negative");
}

namespace {

double TimeMs(const std::function<void()>& f) {
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

DetectionBenchResult BenchDetection(const pipeline::FrameDetector& detect, const cv::Mat& bgr, const cv::Mat& depth_m,
                                    const pipeline::FrameCamera& camera, const pipeline::FrameDetectOptions& chain,
                                    const DetectionBenchOptions& opt, const std::string& frame_name) {
  opt.Check();
  DetectionBenchResult r;
  r.frame = frame_name;
  r.width = depth_m.cols, r.height = depth_m.rows;
  r.camera_factor = pipeline::DetectFrame(detect, bgr, depth_m, &camera, chain).scale.factor;
  r.pyramid_levels = static_cast<double>(chain.pyramid.size());
  const std::vector<std::function<void()>> work = {
      [&] { pipeline::DetectAtScale(detect, bgr, depth_m, r.camera_factor); },
      [&] { pipeline::DetectFrame(detect, bgr, depth_m, &camera, chain); },
      [&] { pipeline::DetectAtScale(detect, bgr, depth_m, 1.0); },
      [&] { pipeline::DetectFrame(detect, bgr, depth_m, nullptr, chain); },
  };
  for (int i = 0; i < opt.warmup; ++i)
    for (const auto& w : work) w();
  std::vector<std::vector<double>> ms(work.size());
  for (int i = 0; i < opt.runs; ++i)
    for (size_t k = 0; k < work.size(); ++k) ms[k].push_back(TimeMs(work[k]));
  r.forward_camera_ms = Median(ms[0]);
  r.whole_camera_ms = Median(ms[1]);
  r.forward_native_ms = Median(ms[2]);
  r.whole_no_camera_ms = Median(ms[3]);
  r.ratio_camera = r.whole_camera_ms / r.forward_camera_ms;
  r.ratio_no_camera = r.whole_no_camera_ms / r.forward_native_ms;
  r.peak_resident_kb = PeakResidentKb();
  return r;
}

}  // namespace grasp::bench
