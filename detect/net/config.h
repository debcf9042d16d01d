// The detector network's description, torch-free: its shape (GraspNetConfig), its loss weights, and a model file's
// meta data (ModelMeta) with their JSON. What a user of grasp::detect_net sees of the network; the libtorch
// modules themselves (grasp_net.h, darknet.h, rotation_conv.h, grasp_loss.h, model_file.h) are internal.
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

#include <grasp/core/json_io.h>
#include <grasp/detect/augment.h>
#include <grasp/detect/rgbd_encoding.h>

namespace grasp::net {

// The angle head of the paper's ablation: regression (1 output), 18 ten-degree classes, or 3 rotated anchors with
// residuals (6 outputs).
enum class AngleHead { kReg, kCls, kRot };
AngleHead AngleHeadFromString(const std::string& s);  // "reg", "cls", "rot"; std::invalid_argument otherwise
std::string ToString(AngleHead h);
int AngleOutputs(AngleHead h);                         // 1, 18, 6

struct GraspNetConfig {
  double width = 1.0;
  int anchors = 1;  // 1 (the 1:1 box 1.99 x 1.99) or 7 (the paper's)
  AngleHead angle_head = AngleHead::kCls;
  bool rem = true;
  bool rotation_activation = true;
  int rem_channels = 256;  // at width 1.0; sets the module's cost
  void Check() const;      // throws std::invalid_argument naming the bad field
};
nlohmann::json ToJson(const GraspNetConfig& c);
// Every key optional (the defaults above), unknown keys refused: width in (0, 4], anchors 1 or 7, angle_head reg,
// cls or rot, rem_channels 8..65536. Throws InputError naming the value's pointer ("c.json: /net/width: ...").
GraspNetConfig GraspNetConfigFromJson(const JsonIn& j);
GraspNetConfig GraspNetConfigFromJson(const nlohmann::json& j, const JsonPlace& where);
// augment.crop_px and input_px (32..8192, input_px a multiple of 32), where present.
void ReadAugmentSizes(const JsonIn& augment, AugmentOptions* o);

// Floating-point operations of one forward pass (multiply-adds counted as 2), convolutions only, for an input of
// size x size pixels (batch 1). Counted from the layer table, not measured.
double GraspNetGflop(const GraspNetConfig& cfg, int size);

// The loss's weights (grasp_loss.h says where each term comes from).
struct LossWeights {
  double coord = 1.0;        // lambda_cd
  double angle = 1.0;        // lambda_ag
  double confidence = 5.0;   // lambda_pr
  double no_object = 1.0;    // YOLO9000's noobject_scale
  double ignore_iou = 0.6;   // YOLO9000's thresh
  double intermediate = 0.5; // the paper's half weight of the REM's intermediate terms
};

// What a model file says about its network besides the weights:
//   {"format": "grasp-model/1", "net": {...GraspNetConfig...}, "augment": {crop_px, input_px},
//    "encoding": {"depth_span_m"}}
// (files written before "format" carry "schema": "grasp-model/1" instead; both are read).
inline constexpr const char* kModelFormat = "grasp-model/1";
struct ModelMeta {
  GraspNetConfig net;
  AugmentOptions augment;      // only crop_px and input_px matter at inference
  RgbdEncodingOptions encoding;
};
nlohmann::json ToJson(const ModelMeta& m);
ModelMeta ModelMetaFromJson(const nlohmann::json& j, const JsonPlace& where);

}  // namespace grasp::net
