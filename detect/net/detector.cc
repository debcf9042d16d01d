#include <grasp/detect/net/detector.h>

#include <algorithm>
#include <map>

#include <grasp/core/io_util.h>
#include <grasp/core/json_io.h>
#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/grasp_loss.h>

namespace grasp::net {

namespace {
std::string AngleHeadName(AngleHead h) { return h == AngleHead::kReg ? "reg" : h == AngleHead::kCls ? "cls" : "rot"; }
}  // namespace

nlohmann::json ToJson(const GraspNetConfig& c) {
  return {{"width", c.width},   {"anchors", c.anchors}, {"angle_head", AngleHeadName(c.angle_head)},
          {"rem", c.rem},       {"rotation_activation", c.rotation_activation},
          {"rem_channels", c.rem_channels}};
}

GraspNetConfig GraspNetConfigFromJson(const nlohmann::json& j, const std::string& where) {
  const JsonFields f(j, where, {"width", "anchors", "angle_head", "rem", "rotation_activation", "rem_channels"});
  GraspNetConfig c;
  std::string head = AngleHeadName(c.angle_head);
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
  return {{"schema", "grasp-model/1"},
          {"net", ToJson(m.net)},
          {"augment", {{"crop_px", m.augment.crop_px}, {"input_px", m.augment.input_px}}},
          {"encoding", {{"depth_span_m", m.encoding.depth_span_m}}}};
}

ModelMeta ModelMetaFromJson(const nlohmann::json& j, const std::string& where) {
  const JsonFields f(j, where, {"schema", "net", "augment", "encoding"});
  if (j.value("schema", "") != "grasp-model/1") throw InputError(where + ": not a grasp-model/1 description");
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

void SaveModel(const std::filesystem::path& path, GraspNet& model, const ModelMeta& meta) {
  torch::serialize::OutputArchive archive;
  model->save(archive);
  archive.write("grasp_config", c10::IValue(ToJson(meta).dump()));
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  const std::filesystem::path tmp = path.string() + ".tmp";
  archive.save_to(tmp.string());
  std::filesystem::rename(tmp, path);
}

GraspNet LoadModel(const std::filesystem::path& path, ModelMeta* meta) {
  const std::string where = path.string();
  if (!std::filesystem::is_regular_file(path)) throw InputError(where + ": model file not found");
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string());
  } catch (const c10::Error& e) {
    throw InputError(where + ": not a readable model archive (corrupted or truncated?)");
  }
  c10::IValue v;
  if (!archive.try_read("grasp_config", v) || !v.isString())
    throw InputError(where + ": model archive has no grasp_config entry (not written by grasp train)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(v.toStringRef());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": grasp_config is not valid JSON");
  }
  *meta = ModelMetaFromJson(j, where);
  GraspNet model(meta->net);
  // libtorch's load replaces each tensor by the stored one without comparing shapes; compare them here.
  std::map<std::string, std::vector<int64_t>> expected;
  for (const auto& p : model->named_parameters()) expected[p.key()] = p.value().sizes().vec();
  for (const auto& b : model->named_buffers()) expected[b.key()] = b.value().sizes().vec();
  try {
    model->load(archive);
  } catch (const c10::Error& e) {
    std::string msg = e.what_without_backtrace();
    throw InputError(where + ": parameters do not fit the model's config (" + msg.substr(0, msg.find('\n')) + ")");
  }
  const auto check = [&](const std::string& name, const torch::Tensor& t) {
    if (t.sizes().vec() != expected.at(name))
      throw InputError(where + ": parameters do not fit the model's config (" + name + " has shape " +
                       c10::str(t.sizes()) + ", the config needs " + c10::str(c10::IntArrayRef(expected.at(name))) +
                       ")");
  };
  for (const auto& p : model->named_parameters()) check(p.key(), p.value());
  for (const auto& b : model->named_buffers()) check(b.key(), b.value());
  return model;
}

Detector Detector::Load(const std::filesystem::path& path) {
  ModelMeta meta;
  GraspNet m = LoadModel(path, &meta);
  return Detector(std::move(m), meta);
}

Detection Detector::Detect(const cv::Mat& bgr, const cv::Mat& depth_m, const DetectOptions& opt) {
  return DetectEncoded(EncodeRgbd(bgr, depth_m, meta_.encoding), opt);
}

Detection Detector::DetectEncoded(const cv::Mat& encoded, const DetectOptions& opt) {
  torch::NoGradGuard ng;
  const FrameInput in = FrameToInput(encoded, meta_.augment, 32);
  const GraspNetOutput out = model_->forward(EncodedToTensor({in.image}));
  std::vector<GraspRect> all = DecodeGrasps(out, 0, meta_.net, 32.0);
  const double inv = 1.0 / in.scale;
  const double w = encoded.cols, h = encoded.rows;
  std::vector<GraspRect> inside;
  for (GraspRect r : all) {
    r.x *= inv, r.y *= inv, r.w *= inv, r.h *= inv;
    if (r.x >= 0 && r.y >= 0 && r.x < w && r.y < h) inside.push_back(r);  // the padding holds no frame
  }
  NmsOptions nms = opt.nms;
  nms.max_keep = std::max(1, opt.max_candidates);
  Detection d;
  for (const GraspRect& r : RotatedNms(inside, nms))
    if (d.ranked.empty() || r.score >= opt.candidate_threshold) d.ranked.push_back(r);
  d.candidates = 0;
  for (const GraspRect& r : d.ranked) d.candidates += r.score >= opt.candidate_threshold;
  return d;
}

}  // namespace grasp::net
