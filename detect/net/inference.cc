#include <grasp/detect/net/inference.h>

#include <memory>

#include <grasp/core/io_util.h>
#include <grasp/detect/net/detector.h>

namespace grasp::net {

namespace {

DetectOptions WithThreshold(double threshold) {
  DetectOptions opt;
  opt.candidate_threshold = threshold;
  return opt;
}

}  // namespace

std::function<std::vector<GraspRect>(const cv::Mat&, const cv::Mat&)> FrameDetectorFromModel(
    const std::filesystem::path& model, double threshold, int max_candidates, double* px_per_m,
    std::string* scale_note) {
  auto det = std::make_shared<Detector>(Detector::Load(model));
  const ModelScale scale = ScaleOf(det->meta());
  if (px_per_m) *px_per_m = scale.px_per_m;
  if (scale_note) *scale_note = scale.Describe();
  DetectOptions opt = WithThreshold(threshold);
  opt.max_candidates = max_candidates;
  return [det, opt](const cv::Mat& bgr, const cv::Mat& depth) { return det->Detect(bgr, depth, opt).ranked; };
}

void ModelFileOptions::Check() const {
  if ((set_scale > 0) != !out.empty()) throw InputError("--set-scale and --out go together");
}

ModelMeta InspectModel(const ModelFileOptions& opt) {
  Detector det = Detector::Load(opt.model);
  ModelMeta meta = det.meta();
  if (opt.set_scale > 0) {
    meta.train_px_per_m = opt.set_scale;
    det.Save(opt.out, meta);
  }
  return meta;
}

}  // namespace grasp::net
