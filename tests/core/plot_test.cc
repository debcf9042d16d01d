#include <grasp/core/plot.h>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace grasp {
namespace {

TEST(Plot, DrawsAnImageOfTheAskedSizeWithTheCurveOnIt) {
  PlotOptions po;
  po.width = 400, po.height = 300, po.title = "t";
  const cv::Mat empty = DrawLinePlot({}, po);
  ASSERT_EQ(empty.type(), CV_8UC3);
  EXPECT_EQ(empty.cols, 400);
  EXPECT_EQ(empty.rows, 300);
  const cv::Mat one = DrawLinePlot({{"a", {1, 2, 3, 4}, {10, 50, 40, 90}}}, po);
  ASSERT_EQ(one.size(), empty.size());
  // The curve changes pixels of the empty plot.
  cv::Mat diff;
  cv::absdiff(one, empty, diff);
  cv::cvtColor(diff, diff, cv::COLOR_BGR2GRAY);
  EXPECT_GT(cv::countNonZero(diff), 100);
}

}  // namespace
}  // namespace grasp
