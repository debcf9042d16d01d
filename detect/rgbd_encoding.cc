#include <grasp/detect/rgbd_encoding.h>

#include <algorithm>
#include <vector>

#include <grasp/core/io_util.h>

namespace grasp {

double MedianValidDepth(const cv::Mat& depth_m) {
  CV_Assert(depth_m.type() == CV_32F);
  std::vector<float> v;
  v.reserve(depth_m.total());
  for (int r = 0; r < depth_m.rows; ++r) {
    const float* p = depth_m.ptr<float>(r);
    for (int c = 0; c < depth_m.cols; ++c)
      if (p[c] > 0) v.push_back(p[c]);
  }
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

cv::Mat EncodeRgbd(const cv::Mat& bgr, const cv::Mat& depth_m, const RgbdEncodingOptions& opt) {
  if (bgr.type() != CV_8UC3 || depth_m.type() != CV_32F || bgr.size() != depth_m.size())
    throw InputError("EncodeRgbd: need an 8-bit colour image and a float depth image of the same size");
  if (!(opt.depth_span_m > 0)) throw InputError("EncodeRgbd: depth_span_m must be positive");
  const double m = MedianValidDepth(depth_m);
  if (m <= 0) throw InputError("EncodeRgbd: the depth image holds no valid pixel");
  cv::Mat out(bgr.size(), CV_32FC3);
  const float k = static_cast<float>(1.0 / (2 * opt.depth_span_m));
  for (int r = 0; r < bgr.rows; ++r) {
    const cv::Vec3b* c = bgr.ptr<cv::Vec3b>(r);
    const float* d = depth_m.ptr<float>(r);
    cv::Vec3f* o = out.ptr<cv::Vec3f>(r);
    for (int x = 0; x < bgr.cols; ++x) {
      const float dn = d[x] > 0 ? std::clamp(0.5f + (static_cast<float>(m) - d[x]) * k, 0.f, 1.f) : 0.5f;
      o[x] = cv::Vec3f(c[x][2] / 255.f, c[x][1] / 255.f, dn);
    }
  }
  return out;
}

}  // namespace grasp
