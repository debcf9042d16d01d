// The trained detector: its model file and inference on whole frames.
//
// Inference searches the whole frame: the encoded frame (R, G, D) is scaled by input_px / crop_px (the scale the
// network was trained at) and padded to a multiple of 32; every cell and anchor gives a rectangle scored by its
// confidence z; rotated-rectangle NMS ranks them; the best is always returned, then every other one above
// `candidate_threshold` (the paper's figures use 0.25), at most `max_candidates`, mapped back to frame pixels.
#pragma once

#include <filesystem>
#include <memory>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/nms.h>
#include <grasp/detect/net/config.h>

namespace grasp::net {

struct DetectOptions {
  double candidate_threshold = 0.25;
  int max_candidates = 20;
  NmsOptions nms;
};

struct Detection {
  std::vector<GraspRect> ranked;  // best first, frame pixels; ranked[0] always present
  int candidates = 0;             // how many of `ranked` score at least the threshold (0 when only the best is)
};

// A model loaded for inference (the network behind a pointer: this header stays free of libtorch).
class Detector {
 public:
  struct Impl;
  explicit Detector(std::unique_ptr<Impl> impl);
  Detector(Detector&&) noexcept;
  Detector& operator=(Detector&&) noexcept;
  ~Detector();
  // Throws InputError naming the file (see ModelMeta for what it holds).
  static Detector Load(const std::filesystem::path& path);
  // bgr CV_8UC3 and depth CV_32F metres of one frame.
  Detection Detect(const cv::Mat& bgr, const cv::Mat& depth_m, const DetectOptions& opt = {});
  // The same on an already encoded frame (CV_32FC3 or CV_8UC3 times 255).
  Detection DetectEncoded(const cv::Mat& encoded, const DetectOptions& opt = {});
  const ModelMeta& meta() const;
  // Writes the model to `path` (atomically) with `meta` as its description; meta.net must be the network it holds
  // (InputError otherwise). For recording what a file lacks (the training scale of a file written before the key).
  void Save(const std::filesystem::path& path, const ModelMeta& meta);

 private:
  friend Impl& ImplOf(Detector& d);
  std::unique_ptr<Impl> impl_;
};

}  // namespace grasp::net
