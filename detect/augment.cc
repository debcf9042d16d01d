#include <grasp/detect/augment.h>

#include <cmath>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>
#include <grasp/core/math.h>

namespace grasp {

void AugmentOptions::Check() const {
  if (crop_px < 32) throw InputError("augment.crop_px must be at least 32 (got " + std::to_string(crop_px) + ")");
  if (input_px < 32) throw InputError("augment.input_px must be at least 32 (got " + std::to_string(input_px) + ")");
  if (!(max_shift_px >= 0)) throw InputError("augment.max_shift_px must be >= 0");
  if (!(depth_dropout >= 0 && depth_dropout <= 1)) throw InputError("augment.depth_dropout must be in [0, 1]");
  if (!(rotate_deg >= 0 && rotate_deg <= 180)) throw InputError("augment.rotate_deg must be in [0, 180]");
  if (!(scale_min > 0 && scale_max >= scale_min)) throw InputError("augment.scale_min/scale_max: need 0 < min <= max");
  if (!(depth_noise >= 0)) throw InputError("augment.depth_noise must be >= 0");
}

GraspRect TransformRect(const GraspRect& r, const cv::Matx23d& a) {
  Corners c = ToCorners(r);
  for (Vec2& p : c) {
    const double x = a(0, 0) * p.x() + a(0, 1) * p.y() + a(0, 2);
    const double y = a(1, 0) * p.x() + a(1, 1) * p.y() + a(1, 2);
    p = {x, y};
  }
  GraspRect out = FromCorners(c);
  out.score = r.score;
  return out;
}

namespace {

cv::Mat ToFloat(const cv::Mat& encoded) {
  if (encoded.type() == CV_32FC3) return encoded;
  if (encoded.type() != CV_8UC3) throw InputError("encoded image must be CV_32FC3 or CV_8UC3");
  cv::Mat f;
  encoded.convertTo(f, CV_32FC3, 1.0 / 255);
  return f;
}

// Frame -> view: move (cx, cy) to the origin, flip, turn by `angle` (CCW on screen), scale so the crop fills the
// view, move to the view's centre.
cv::Matx23d ViewMap(double cx, double cy, double angle_rad, double scale, bool flip, const AugmentOptions& opt) {
  const double s = scale * opt.input_px / opt.crop_px;
  const double c = std::cos(angle_rad), sn = std::sin(angle_rad);
  const double f = flip ? -1 : 1;
  // A CCW turn on screen with y down is [c s; -s c] applied to (x, y).
  const cv::Matx22d rot(c, sn, -sn, c);
  const cv::Matx22d m = s * rot * cv::Matx22d(f, 0, 0, 1);
  const double h = opt.input_px / 2.0;
  const cv::Vec2d t = cv::Vec2d(h, h) - m * cv::Vec2d(cx, cy);
  return {m(0, 0), m(0, 1), t[0], m(1, 0), m(1, 1), t[1]};
}

TrainingView Render(const cv::Mat& encoded, const std::vector<GraspRect>& rects, const cv::Matx23d& a,
                    const AugmentOptions& opt, bool fill_no_image = false) {
  TrainingView v;
  if (fill_no_image)
    cv::warpAffine(ToFloat(encoded), v.image, cv::Mat(a), cv::Size(opt.input_px, opt.input_px), cv::INTER_LINEAR,
                   cv::BORDER_CONSTANT, cv::Scalar(0, 0, kNoImageDepth));
  else
    cv::warpAffine(ToFloat(encoded), v.image, cv::Mat(a), cv::Size(opt.input_px, opt.input_px), cv::INTER_LINEAR,
                   cv::BORDER_REPLICATE);
  for (const GraspRect& r : rects) {
    const GraspRect t = TransformRect(r, a);
    if (t.x >= 0 && t.y >= 0 && t.x < opt.input_px && t.y < opt.input_px) v.rects.push_back(t);
  }
  return v;
}

}  // namespace

TrainingView MakeTrainingView(const cv::Mat& encoded, const std::vector<GraspRect>& rects, const AugmentOptions& opt,
                              std::mt19937_64* rng, const ViewSource& source) {
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  const double shift = source.max_shift_px >= 0 ? source.max_shift_px : opt.max_shift_px;
  const double cx = encoded.cols / 2.0 + shift * u(*rng);
  const double cy = encoded.rows / 2.0 + shift * u(*rng);
  const double angle = opt.rotate_deg * kPi / 180 * u(*rng);
  const double scale = opt.scale_min + (opt.scale_max - opt.scale_min) * u01(*rng);
  const bool flip = opt.flip && u01(*rng) < 0.5;
  TrainingView v = Render(encoded, rects, ViewMap(cx, cy, angle, scale, flip, opt), opt, source.fill_no_image);
  // Drawn only when on, so that runs without it keep their random sequence.
  if (opt.depth_dropout > 0 && u01(*rng) < opt.depth_dropout) {
    std::vector<cv::Mat> ch;
    cv::split(v.image, ch);
    ch[2].setTo(kNoImageDepth);
    cv::merge(ch, v.image);
    return v;
  }
  if (opt.depth_noise > 0) {
    cv::Mat noise(v.image.size(), CV_32F);
    std::normal_distribution<float> n(0.f, static_cast<float>(opt.depth_noise));
    for (int y = 0; y < noise.rows; ++y)
      for (int x = 0; x < noise.cols; ++x) noise.at<float>(y, x) = n(*rng);
    std::vector<cv::Mat> ch;
    cv::split(v.image, ch);
    ch[2] = cv::min(cv::max(ch[2] + noise, 0.0), 1.0);
    cv::merge(ch, v.image);
  }
  return v;
}

void SkipTrainingView(const AugmentOptions& opt, std::mt19937_64* rng) {
  // MakeTrainingView's draws, in its order: the centre (2), the angle, the scale, the flip (only when on), the
  // depth dropout (only when on; a dropped view draws nothing more), the depth noise (one per view pixel).
  std::uniform_real_distribution<double> u(-1, 1), u01(0, 1);
  for (int i = 0; i < 3; ++i) u(*rng);
  u01(*rng);
  if (opt.flip) u01(*rng);
  if (opt.depth_dropout > 0 && u01(*rng) < opt.depth_dropout) return;
  if (opt.depth_noise > 0) {
    std::normal_distribution<float> n(0.f, static_cast<float>(opt.depth_noise));
    for (long i = 0, end = static_cast<long>(opt.input_px) * opt.input_px; i < end; ++i) n(*rng);
  }
}

TrainingView MakeCentreView(const cv::Mat& encoded, const std::vector<GraspRect>& rects, const AugmentOptions& opt) {
  return Render(encoded, rects, ViewMap(encoded.cols / 2.0, encoded.rows / 2.0, 0, 1, false, opt), opt);
}

FrameInput FrameToInput(const cv::Mat& encoded, const AugmentOptions& opt, int stride) {
  FrameInput in;
  in.scale = static_cast<double>(opt.input_px) / opt.crop_px;
  const int w = static_cast<int>(std::lround(encoded.cols * in.scale));
  const int h = static_cast<int>(std::lround(encoded.rows * in.scale));
  cv::Mat resized;
  cv::resize(ToFloat(encoded), resized, cv::Size(w, h), 0, 0, cv::INTER_AREA);
  const int pw = (w + stride - 1) / stride * stride, ph = (h + stride - 1) / stride * stride;
  cv::copyMakeBorder(resized, in.image, 0, ph - h, 0, pw - w, cv::BORDER_REPLICATE);
  return in;
}

}  // namespace grasp
