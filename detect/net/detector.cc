#include <grasp/detect/net/detector.h>

#include <algorithm>
#include <memory>

#include <grasp/core/io_util.h>
#include <grasp/detect/net/config_io.h>
#include <grasp/detect/net/darknet.h>
#include <grasp/detect/net/grasp_loss.h>
#include <grasp/detect/net/model_file.h>

namespace grasp::net {

Detector::Detector(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) { impl_->model->eval(); }
Detector::Detector(Detector&&) noexcept = default;
Detector& Detector::operator=(Detector&&) noexcept = default;
Detector::~Detector() = default;

Detector MakeDetector(GraspNet model, ModelMeta meta) {
  return Detector(std::make_unique<Detector::Impl>(Detector::Impl{std::move(model), std::move(meta)}));
}

Detector::Impl& ImplOf(Detector& d) { return *d.impl_; }
GraspNet& DetectorModel(Detector& det) { return ImplOf(det).model; }

Detector Detector::Load(const std::filesystem::path& path) {
  ModelMeta meta;
  GraspNet m = LoadModel(path, &meta);
  return MakeDetector(std::move(m), meta);
}

const ModelMeta& Detector::meta() const { return impl_->meta; }

void Detector::Save(const std::filesystem::path& path, const ModelMeta& meta) {
  if (ToJson(meta.net) != ToJson(impl_->meta.net))
    throw InputError(path.string() + ": the description's network differs from the model's");
  SaveModel(path, impl_->model, meta);
  impl_->meta = meta;
}

Detection Detector::Detect(const cv::Mat& bgr, const cv::Mat& depth_m, const DetectOptions& opt) {
  return DetectEncoded(EncodeRgbd(bgr, depth_m, impl_->meta.encoding), opt);
}

Detection Detector::DetectEncoded(const cv::Mat& encoded, const DetectOptions& opt) {
  torch::NoGradGuard ng;
  const FrameInput in = FrameToInput(encoded, impl_->meta.augment, 32);
  const GraspNetOutput out = impl_->model->forward(EncodedToTensor({in.image}));
  std::vector<GraspRect> all = DecodeGrasps(out, 0, impl_->meta.net, 32.0);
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
