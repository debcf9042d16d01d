#include <grasp/detect/overlay.h>

#include <set>

#include <opencv2/imgproc.hpp>

#include <grasp/core/image_io.h>

namespace grasp {

void DrawRect(cv::Mat& img, const Corners& c, const cv::Scalar& opening_color, const cv::Scalar& plate_color,
              int thickness) {
  auto pt = [](const Vec2& p) { return cv::Point(cvRound(p.x() * 16), cvRound(p.y() * 16)); };
  const int shift = 4;  // sub-pixel drawing
  cv::line(img, pt(c[0]), pt(c[1]), opening_color, thickness, cv::LINE_AA, shift);
  cv::line(img, pt(c[2]), pt(c[3]), opening_color, thickness, cv::LINE_AA, shift);
  cv::line(img, pt(c[1]), pt(c[2]), plate_color, thickness, cv::LINE_AA, shift);
  cv::line(img, pt(c[3]), pt(c[0]), plate_color, thickness, cv::LINE_AA, shift);
}

cv::Mat DrawOverlay(const cv::Mat& bgr, const std::vector<LabelledGrasp>& truth, const std::vector<GraspRect>& preds,
                    bool mark_best) {
  cv::Mat out = bgr.clone();
  for (const auto& t : truth) DrawRect(out, t.corners, {255, 128, 0}, {255, 128, 0}, 1);
  for (size_t i = preds.size(); i-- > 0;) {
    const Corners c = ToCorners(preds[i]);
    if (i == 0 && mark_best)
      DrawRect(out, c, {0, 200, 0}, {0, 0, 255}, 2);
    else
      DrawRect(out, c, {0, 0, 0}, {0, 0, 0}, 1);
  }
  return out;
}

cv::Mat ColorizeDepth(const cv::Mat& depth_m) {
  cv::Mat valid = depth_m > 0;
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth_m, &lo, &hi, nullptr, nullptr, valid);
  cv::Mat norm;
  depth_m.convertTo(norm, CV_8U, hi > lo ? 255.0 / (hi - lo) : 1.0, hi > lo ? -255.0 * lo / (hi - lo) : 0.0);
  cv::Mat color;
  cv::applyColorMap(norm, color, cv::COLORMAP_VIRIDIS);
  color.setTo(cv::Scalar(0, 0, 0), ~valid);
  return color;
}

int WriteOverlays(const Dataset& ds, const Predictions& pred, const std::filesystem::path& out_dir,
                  const std::vector<std::string>& ids, int max_candidates) {
  const std::set<std::string> only(ids.begin(), ids.end());
  int n = 0;
  for (const Sample& s : ds.samples) {
    if (!only.empty() && !only.count(s.id)) continue;
    std::vector<GraspRect> preds;
    if (const ImagePredictions* ip = pred.Find(s.id))
      for (const auto& g : ip->grasps)
        if (static_cast<int>(preds.size()) < max_candidates) preds.push_back(g.rect);
    WriteImageAtomic(out_dir / (s.id + "_overlay.png"), DrawOverlay(ReadColor(s.rgb_path), s.positives, preds));
    ++n;
  }
  return n;
}

}  // namespace grasp
