// The JSON of config.h's network description: GraspNetConfig (a training config's and a model file's "net") and a
// model file's meta data (ModelMeta, the format config.h's comment shows), torch-free.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include <grasp/core/json_io.h>
#include <grasp/detect/augment.h>
#include <grasp/detect/net/config.h>

namespace grasp::net {

nlohmann::json ToJson(const GraspNetConfig& c);
// Every key optional (GraspNetConfig's defaults), unknown keys refused: width in (0, 4], anchors 1 or 7,
// angle_head reg, cls or rot, rem_channels 8..65536. Throws InputError naming the value's pointer
// ("c.json: /net/width: ...").
GraspNetConfig GraspNetConfigFromJson(const JsonIn& j);
GraspNetConfig GraspNetConfigFromJson(const nlohmann::json& j, const JsonPlace& where);
// augment.crop_px and input_px (32..8192, input_px a multiple of 32), where present.
void ReadAugmentSizes(const JsonIn& augment, AugmentOptions* o);

nlohmann::json ToJson(const ModelMeta& m);
ModelMeta ModelMetaFromJson(const nlohmann::json& j, const JsonPlace& where);
// A model file's description as `grasp model` prints it: ToJson(m) indented by 2, then "training scale: " and
// ScaleOf(m).Describe(), each line ending in a newline.
std::string DescribeModelMeta(const ModelMeta& m);

}  // namespace grasp::net
