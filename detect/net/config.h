// The detector network's description, torch-free: its shape (GraspNetConfig), its loss weights, and a model file's
// meta data (ModelMeta); their JSON is in config_io.h. What a user of grasp::detect_net sees of the network; the
// libtorch modules themselves (grasp_net.h, darknet.h, rotation_conv.h, grasp_loss.h, model_file.h) are internal.
#pragma once

#include <string>

#include <grasp/detect/augment.h>
#include <grasp/detect/rgbd_encoding.h>

namespace grasp::net {

// The angle head of the paper's ablation: regression (1 output), 18 ten-degree classes, or 3 rotated anchors with
// residuals (6 outputs).
enum class AngleHead { kReg, kCls, kRot };
AngleHead AngleHeadFromString(const std::string& s);  // "reg", "cls", "rot"; std::invalid_argument otherwise
std::string ToString(AngleHead h);
int AngleOutputs(AngleHead h);  // 1, 18, 6

struct GraspNetConfig {
  double width = 1.0;
  int anchors = 1;  // 1 (the 1:1 box 1.99 x 1.99) or 7 (the paper's)
  AngleHead angle_head = AngleHead::kCls;
  bool rem = true;
  bool rotation_activation = true;
  int rem_channels = 256;  // at width 1.0; sets the module's cost
  void Check() const;      // throws std::invalid_argument naming the bad field
};

// Floating-point operations of one forward pass (multiply-adds counted as 2), convolutions only, for an input of
// size x size pixels (batch 1). Counted from the layer table, not measured.
double GraspNetGflop(const GraspNetConfig& cfg, int size);

// The loss's weights (grasp_loss.h says where each term comes from).
struct LossWeights {
  double coord = 1.0;         // lambda_cd
  double angle = 1.0;         // lambda_ag
  double confidence = 5.0;    // lambda_pr
  double no_object = 1.0;     // YOLO9000's noobject_scale
  double ignore_iou = 0.6;    // YOLO9000's thresh
  double intermediate = 0.5;  // the paper's half weight of the REM's intermediate terms
};

// What a model file says about its network besides the weights:
//   {"format": "grasp-model/1", "net": {...GraspNetConfig...}, "augment": {crop_px, input_px},
//    "encoding": {"depth_span_m"}, "scale": {"px_per_m"}}
// (files written before "format" carry "schema": "grasp-model/1" instead; both are read; files written before
// "scale" record no scale).
inline constexpr const char* kModelFormat = "grasp-model/1";
// Pixels per metre at the table of Cornell's frames, the scale the shipped models were trained at: its nominal
// Kinect focal length (585.6 px) over its median table range (1.203 m over the 80 frames of cornell/01).
inline constexpr double kCornellPixelsPerM = 585.6 / 1.203;
struct ModelMeta {
  GraspNetConfig net;
  AugmentOptions augment;  // only crop_px and input_px matter at inference
  RgbdEncodingOptions encoding;
  // Pixels per metre at the table of the frames it was trained on (TrainConfig::train_px_per_m); 0: the file
  // records none (written before the key), and Cornell's is assumed (ScaleOf).
  double train_px_per_m = 0;
};
// The model's training scale and whether the file records it or Cornell's is assumed.
struct ModelScale {
  double px_per_m;
  bool recorded;
  std::string Describe() const;  // "487 px/m, recorded in the model file" or "... assumed (Cornell's) ..."
};
ModelScale ScaleOf(const ModelMeta& m);

}  // namespace grasp::net
