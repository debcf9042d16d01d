#include <grasp/core/plot.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/imgproc.hpp>

#include <grasp/core/io_util.h>

namespace grasp {

namespace {

// A round tick step giving about `n` ticks over `range`.
double TickStep(double range, int n) {
  const double raw = range / n, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

std::string Fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return b;
}

}  // namespace

cv::Mat DrawLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& opt) {
  double x0 = std::numeric_limits<double>::max(), x1 = -x0, y0 = x0, y1 = -x0;
  for (const PlotSeries& s : series) {
    if (s.x.size() != s.y.size())
      throw InputError("plot series \"" + s.label + "\": " + std::to_string(s.x.size()) + " x values but " +
                       std::to_string(s.y.size()) + " y values");
    for (size_t i = 0; i < s.x.size(); ++i) {
      x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
    }
  }
  if (x0 > x1) x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  if (x1 - x0 < 1e-9) x1 = x0 + 1;
  if (opt.y_min < opt.y_max) y0 = opt.y_min, y1 = opt.y_max;
  if (y1 - y0 < 1e-9) y1 = y0 + 1;

  cv::Mat img(opt.height, opt.width, CV_8UC3, cv::Scalar(255, 255, 255));
  const int left = 70, right = 20, top = 40, bottom = 55;
  const cv::Rect area(left, top, opt.width - left - right, opt.height - top - bottom);
  const auto px = [&](double x, double y) {
    return cv::Point(static_cast<int>(std::lround(area.x + (x - x0) / (x1 - x0) * area.width)),
                     static_cast<int>(std::lround(area.y + area.height - (y - y0) / (y1 - y0) * area.height)));
  };
  const cv::Scalar black(0, 0, 0), grey(220, 220, 220);
  const int font = cv::FONT_HERSHEY_SIMPLEX;
  const double xs = TickStep(x1 - x0, 8), ys = TickStep(y1 - y0, 8);
  for (double t = std::ceil(x0 / xs) * xs; t <= x1 + 1e-9; t += xs) {
    cv::line(img, px(t, y0), px(t, y1), grey, 1);
    cv::putText(img, Fmt(t), px(t, y0) + cv::Point(-10, 20), font, 0.45, black, 1, cv::LINE_AA);
  }
  for (double t = std::ceil(y0 / ys) * ys; t <= y1 + 1e-9; t += ys) {
    cv::line(img, px(x0, t), px(x1, t), grey, 1);
    cv::putText(img, Fmt(t), px(x0, t) + cv::Point(-45, 5), font, 0.45, black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, area, black, 1);
  cv::putText(img, opt.x_label, cv::Point(area.x + area.width / 2 - 30, opt.height - 12), font, 0.55, black, 1,
              cv::LINE_AA);
  cv::putText(img, opt.y_label, cv::Point(5, top - 12), font, 0.55, black, 1, cv::LINE_AA);
  int base = 0;
  const cv::Size ts = cv::getTextSize(opt.title, font, 0.6, 1, &base);
  cv::putText(img, opt.title, cv::Point(std::max(left + 120, area.x + (area.width - ts.width) / 2), top - 12), font,
              0.6, black, 1, cv::LINE_AA);

  static const cv::Scalar kColours[] = {{200, 80, 30}, {40, 40, 220}, {40, 160, 40}, {180, 40, 180},
                                        {0, 140, 220}, {120, 120, 0}, {90, 90, 90},  {0, 0, 0}};
  int legend_w = 0;  // the legend sits in the top right corner, as wide as its longest label
  for (const PlotSeries& s : series)
    legend_w = std::max(legend_w, cv::getTextSize(s.label, font, 0.45, 1, &base).width);
  const int legend_x = std::max(area.x + 5, area.x + area.width - legend_w - 45);
  for (size_t k = 0; k < series.size(); ++k) {
    const cv::Scalar c = kColours[k % 8];
    const PlotSeries& s = series[k];
    for (size_t i = 1; i < s.x.size(); ++i)
      cv::line(img, px(s.x[i - 1], std::clamp(s.y[i - 1], y0, y1)), px(s.x[i], std::clamp(s.y[i], y0, y1)), c, 2,
               cv::LINE_AA);
    const cv::Point l(legend_x, area.y + 20 + 20 * static_cast<int>(k));
    cv::line(img, l, l + cv::Point(25, 0), c, 2, cv::LINE_AA);
    cv::putText(img, s.label, l + cv::Point(32, 5), font, 0.45, black, 1, cv::LINE_AA);
  }
  return img;
}

}  // namespace grasp
