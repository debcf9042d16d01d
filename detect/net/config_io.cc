#include <grasp/detect/net/config_io.h>

#include <stdexcept>
#include <string>

#include <grasp/core/io_util.h>

namespace grasp::net {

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

std::string DescribeModelMeta(const ModelMeta& m) {
  return ToJson(m).dump(2) + "\n" + "training scale: " + ScaleOf(m).Describe() + "\n";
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
