#include <grasp/detect/net/config.h>

#include <cstdio>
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
  return {{"width", c.width},
          {"anchors", c.anchors},
          {"angle_head", ToString(c.angle_head)},
          {"rem", c.rem},
          {"rotation_activation", c.rotation_activation},
          {"rem_channels", c.rem_channels}};
}

GraspNetConfig GraspNetConfigFromJson(const JsonIn& j) {
  j.Object({"width", "anchors", "angle_head", "rem", "rotation_activation", "rem_channels"});
  GraspNetConfig c;
  j.Get("width", &c.width, {0, 4, true, false});
  if (const auto a = j.Find("anchors")) {
    c.anchors = a->Int(NumberRange::Closed(1, 7));
    if (c.anchors != 1 && c.anchors != 7) a->Fail("must be 1 or 7, got " + std::to_string(c.anchors));
  }
  if (const auto h = j.Find("angle_head")) c.angle_head = AngleHeadFromString(h->OneOf({"reg", "cls", "rot"}));
  j.Get("rem", &c.rem);
  j.Get("rotation_activation", &c.rotation_activation);
  j.Get("rem_channels", &c.rem_channels, NumberRange::Closed(8, 65536));
  try {
    c.Check();
  } catch (const std::invalid_argument& e) {
    j.Fail(e.what());
  }
  return c;
}

GraspNetConfig GraspNetConfigFromJson(const nlohmann::json& j, const JsonPlace& where) {
  return GraspNetConfigFromJson(JsonIn(j, where));
}

void ReadAugmentSizes(const JsonIn& a, AugmentOptions* o) {
  a.Get("crop_px", &o->crop_px, NumberRange::Closed(32, 8192));
  if (const auto v = a.Find("input_px")) {
    o->input_px = v->Int(NumberRange::Closed(32, 8192));
    if (o->input_px % 32 != 0)
      v->Fail("must be a multiple of 32 (the network's stride), got " + std::to_string(o->input_px));
  }
}

nlohmann::json ToJson(const ModelMeta& m) {
  nlohmann::json j = {{"format", kModelFormat},
                      {"net", ToJson(m.net)},
                      {"augment", {{"crop_px", m.augment.crop_px}, {"input_px", m.augment.input_px}}},
                      {"encoding", {{"depth_span_m", m.encoding.depth_span_m}}}};
  if (m.train_px_per_m > 0) j["scale"] = {{"px_per_m", m.train_px_per_m}};
  return j;
}

ModelScale ScaleOf(const ModelMeta& m) {
  return m.train_px_per_m > 0 ? ModelScale{m.train_px_per_m, true} : ModelScale{kCornellPixelsPerM, false};
}

std::string ModelScale::Describe() const {
  char b[160];
  std::snprintf(b, sizeof b,
                recorded ? "%.0f px/m, recorded in the model file"
                         : "%.0f px/m, assumed (Cornell's: the model file records no scale)",
                px_per_m);
  return b;
}

ModelMeta ModelMetaFromJson(const nlohmann::json& json, const JsonPlace& where) {
  const JsonIn j(json, where);
  j.Object({"format", "schema", "net", "augment", "encoding", "scale"});
  CheckFormatTag(json, kModelFormat, where);
  ModelMeta m;
  if (const auto n = j.Find("net")) m.net = GraspNetConfigFromJson(*n);
  if (const auto a = j.Find("augment")) {
    a->Object({"crop_px", "input_px"});
    ReadAugmentSizes(*a, &m.augment);
  }
  m.augment.Check();
  if (const auto e = j.Find("encoding")) {
    e->Object({"depth_span_m"});
    e->Get("depth_span_m", &m.encoding.depth_span_m, NumberRange::Positive(10));
  }
  if (const auto s = j.Find("scale")) {
    s->Object({"px_per_m"});
    m.train_px_per_m = (*s)["px_per_m"].Number(NumberRange::Positive(1e6));
  }
  return m;
}

}  // namespace grasp::net
