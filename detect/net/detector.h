// The trained detector: its model file and inference on whole frames.
//
// Model file (one libtorch archive, written atomically): the network's parameters and buffers plus a string entry
// "grasp_config" holding {"schema": "grasp-model/1", "net": {...GraspNetConfig...}, "augment": {crop_px,
// input_px}, "encoding": {"depth_span_m"}}, so a model file alone says how to build and feed its network.
//
// Inference searches the whole frame: the encoded frame (R, G, D) is scaled by input_px / crop_px (the scale the
// network was trained at) and padded to a multiple of 32; every cell and anchor gives a rectangle scored by its
// confidence z; rotated-rectangle NMS ranks them; the best is always returned, then every other one above
// `candidate_threshold` (the paper's figures use 0.25), at most `max_candidates`, mapped back to frame pixels.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <grasp/detect/augment.h>
#include <grasp/detect/grasp_rect.h>
#include <grasp/detect/nms.h>
#include <grasp/detect/net/grasp_net.h>
#include <grasp/detect/rgbd_encoding.h>

namespace grasp::net {

struct ModelMeta {
  GraspNetConfig net;
  AugmentOptions augment;      // only crop_px and input_px matter at inference
  RgbdEncodingOptions encoding;
};
nlohmann::json ToJson(const GraspNetConfig& c);
GraspNetConfig GraspNetConfigFromJson(const nlohmann::json& j, const std::string& where);
nlohmann::json ToJson(const ModelMeta& m);
ModelMeta ModelMetaFromJson(const nlohmann::json& j, const std::string& where);

// Writes model + meta atomically.
void SaveModel(const std::filesystem::path& path, GraspNet& model, const ModelMeta& meta);
// Throws InputError naming the file when it is missing, not a model archive, lacks the config, or its parameters do
// not fit the config (a truncated or mismatched file).
GraspNet LoadModel(const std::filesystem::path& path, ModelMeta* meta);

struct DetectOptions {
  double candidate_threshold = 0.25;
  int max_candidates = 20;
  NmsOptions nms;
};

struct Detection {
  std::vector<GraspRect> ranked;  // best first, frame pixels; ranked[0] always present
  int candidates = 0;             // how many of `ranked` score at least the threshold (0 when only the best is)
};

class Detector {
 public:
  Detector(GraspNet model, ModelMeta meta) : model_(std::move(model)), meta_(std::move(meta)) { model_->eval(); }
  static Detector Load(const std::filesystem::path& path);
  // bgr CV_8UC3 and depth CV_32F metres of one frame.
  Detection Detect(const cv::Mat& bgr, const cv::Mat& depth_m, const DetectOptions& opt = {});
  // The same on an already encoded frame (CV_32FC3 or CV_8UC3 times 255).
  Detection DetectEncoded(const cv::Mat& encoded, const DetectOptions& opt = {});
  const ModelMeta& meta() const { return meta_; }
  GraspNet& model() { return model_; }

 private:
  GraspNet model_;
  ModelMeta meta_;
};

}  // namespace grasp::net
