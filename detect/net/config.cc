#include <grasp/detect/net/config.h>

#include <stdexcept>

#include <nlohmann/json.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>

namespace grasp::net {

AngleHead AngleHeadFromString(const std::string& s) {
  if (s == "reg") return AngleHead::kReg;
  if (s == "cls") return AngleHead::kCls;
  if (s == "rot") return AngleHead::kRot;
  throw std::invalid_argument("angle_head \"" + s + "\" is not one of reg, cls, rot");
}

std::string ToString(AngleHead h) { return h == AngleHead::kReg ? "reg" : h == AngleHead::kCls ? "cls" : "rot"; }

int AngleOutputs(AngleHead h) { return h == AngleHead::kReg ? 1 : h == AngleHead::kCls ? 18 : 6; }

void GraspNetConfig::Check() const {
  if (!(width > 0 && width <= 4)) throw std::invalid_argument("width must be in (0, 4]");
  if (anchors != 1 && anchors != 7) throw std::invalid_argument("anchors must be 1 or 7");
  if (rem_channels < 8) throw std::invalid_argument("rem_channels must be at least 8");
}

nlohmann::json ToJson(const GraspNetConfig& c) {
  return {{"width", c.width},   {"anchors", c.anchors}, {"angle_head", ToString(c.angle_head)},
          {"rem", c.rem},       {"rotation_activation", c.rotation_activation},
          {"rem_channels", c.rem_channels}};
}

GraspNetConfig GraspNetConfigFromJson(const nlohmann::json& j, const std::string& where) {
  const JsonFields f(j, where, {"width", "anchors", "angle_head", "rem", "rotation_activation", "rem_channels"});
  GraspNetConfig c;
  std::string head = ToString(c.angle_head);
  f.Get("width", &c.width);
  f.Get("anchors", &c.anchors);
  f.Get("angle_head", &head);
  f.Get("rem", &c.rem);
  f.Get("rotation_activation", &c.rotation_activation);
  f.Get("rem_channels", &c.rem_channels);
  try {
    c.angle_head = AngleHeadFromString(head);
    c.Check();
  } catch (const std::invalid_argument& e) {
    throw InputError(where + ": " + e.what());
  }
  return c;
}

nlohmann::json ToJson(const ModelMeta& m) {
  return {{"format", kModelFormat},
          {"net", ToJson(m.net)},
          {"augment", {{"crop_px", m.augment.crop_px}, {"input_px", m.augment.input_px}}},
          {"encoding", {{"depth_span_m", m.encoding.depth_span_m}}}};
}

ModelMeta ModelMetaFromJson(const nlohmann::json& j, const std::string& where) {
  const JsonFields f(j, where, {"format", "schema", "net", "augment", "encoding"});
  if (FormatTag(j) != kModelFormat) throw InputError(where + ": not a grasp-model/1 description");
  ModelMeta m;
  m.net = GraspNetConfigFromJson(f.Sub("net"), f.Where("net"));
  const JsonFields a(f.Sub("augment"), f.Where("augment"), {"crop_px", "input_px"});
  a.Get("crop_px", &m.augment.crop_px);
  a.Get("input_px", &m.augment.input_px);
  m.augment.Check();
  const JsonFields e(f.Sub("encoding"), f.Where("encoding"), {"depth_span_m"});
  e.Get("depth_span_m", &m.encoding.depth_span_m);
  if (!(m.encoding.depth_span_m > 0)) throw InputError(where + ": encoding.depth_span_m must be positive");
  return m;
}

}  // namespace grasp::net
