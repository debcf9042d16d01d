// The trained model as the commands use it, loaded from its file: a whole-frame detector loaded once with the pixel
// scale it was trained at (every verb runs it through pipeline/detect_frame.h's chain), and
// a model file's description, with its training scale recorded into a copy (`grasp model`). Torch-free (the
// network stays behind Detector).
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/net/config.h>

namespace grasp::net {

// The model loaded once, as a whole-frame detector of ranked rectangles: at most `max_candidates` (after NMS), the
// best always, the others when they score at least `threshold`. When given, *px_per_m is set to the pixel scale
// the model was trained at (ScaleOf) and *scale_note to ModelScale::Describe. Throws InputError naming the file.
std::function<std::vector<GraspRect>(const cv::Mat& bgr, const cv::Mat& depth_m)> FrameDetectorFromModel(
    const std::filesystem::path& model, double threshold, int max_candidates, double* px_per_m = nullptr,
    std::string* scale_note = nullptr);

// `grasp model`: a model file, and optionally the pixel scale to record in a copy of it.
struct ModelFileOptions {
  std::string model;     // the model file
  double set_scale = 0;  // > 0: pixels per metre at the table of the frames it was trained on, recorded ...
  std::string out;       // ... in this copy (may be the model file itself)
  void Check() const;    // throws InputError "--set-scale and --out go together" unless both or neither are set
};
// Loads the model file's description; with set_scale > 0, writes the copy to `out` with that training scale and
// returns the description as written. Throws InputError naming the model file, OutputError naming the copy.
ModelMeta InspectModel(const ModelFileOptions& opt);

}  // namespace grasp::net
