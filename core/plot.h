// Line plots drawn with OpenCV (the paper's Fig. 5: validation accuracy over epochs, one line per run).
#pragma once

#include <string>
#include <vector>

#include <opencv2/core.hpp>

namespace grasp {

struct PlotSeries {
  std::string label;
  std::vector<double> x, y;
};

struct PlotOptions {
  std::string title, x_label = "epoch", y_label = "accuracy (%)";
  int width = 800, height = 500;
  // y range; when y_min >= y_max it is taken from the data.
  double y_min = 0, y_max = 100;
};

// White background, axes with ticks, one coloured line per series and a legend. Throws InputError when a series'
// x and y differ in length.
cv::Mat DrawLinePlot(const std::vector<PlotSeries>& series, const PlotOptions& opt = {});

}  // namespace grasp
