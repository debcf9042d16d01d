// The whole-detection bench (bench/bench_detection.h): the four timings are taken, the ratios are theirs, the
// chain's factor with the camera is the one DetectFrame chooses, and the JSON carries every key.
#include <grasp/bench/bench_detection.h>
#include <grasp/bench/bench_detection_io.h>

#include <gtest/gtest.h>

namespace grasp::bench {
namespace {

TEST(BenchDetection, TimesTheForwardPassAndTheWholeChainSideBySide) {
  cv::Mat bgr(240, 320, CV_8UC3, cv::Scalar(90, 90, 90));
  cv::Mat depth(240, 320, CV_32F, cv::Scalar(0.7f));
  depth(cv::Rect(145, 75, 30, 90)).setTo(0.66f);
  int calls = 0;
  const pipeline::FrameDetector detect = [&calls](const cv::Mat&, const cv::Mat& d) {
    ++calls;
    GraspRect r;
    r.x = 0.5 * d.cols, r.y = 0.5 * d.rows, r.w = 20, r.h = 10, r.score = 0.8;
    return std::vector<GraspRect>{r};
  };
  pipeline::FrameCamera camera;
  camera.K.width = 320, camera.K.height = 240, camera.K.fx = camera.K.fy = 300, camera.K.cx = 159.5,
  camera.K.cy = 119.5;
  pipeline::FrameDetectOptions chain;
  chain.model_px_per_m = 214.3;  // half the frame's 428.6 px per metre at the table
  DetectionBenchOptions opt;
  opt.runs = 3, opt.warmup = 1;
  const DetectionBenchResult r = BenchDetection(detect, bgr, depth, camera, chain, opt, "box");
  EXPECT_NEAR(r.camera_factor, 0.5, 0.01);
  EXPECT_EQ(r.pyramid_levels, 4);
  // One choice of the factor, then per run: 1 + 1 + 1 + 4 (the pyramid's levels) detector calls.
  EXPECT_EQ(calls, 1 + (opt.runs + opt.warmup) * 7);
  EXPECT_GT(r.forward_camera_ms, 0);
  EXPECT_GT(r.whole_no_camera_ms, 0);
  EXPECT_DOUBLE_EQ(r.ratio_camera, r.whole_camera_ms / r.forward_camera_ms);
  EXPECT_DOUBLE_EQ(r.ratio_no_camera, r.whole_no_camera_ms / r.forward_native_ms);
  const nlohmann::json j = ToJson(r, opt);
  EXPECT_EQ(j["format"], "grasp-bench-detection/1");
  for (const char* key :
       {"frame", "width", "height", "runs", "camera_factor", "pyramid_levels", "forward_camera_ms", "whole_camera_ms",
        "forward_native_ms", "whole_no_camera_ms", "ratio_camera", "ratio_no_camera", "peak_resident_mb"})
    EXPECT_TRUE(j.contains(key)) << key;
  opt.runs = 0;
  EXPECT_THROW(BenchDetection(detect, bgr, depth, camera, chain, opt, "box"), InputError);
}

}  // namespace
}  // namespace grasp::bench
