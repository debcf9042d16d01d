#include <grasp/detect/overlay.h>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

namespace grasp {
namespace {

int Changed(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  cv::cvtColor(d, d, cv::COLOR_BGR2GRAY);
  return cv::countNonZero(d);
}

TEST(Overlay, DrawsOnACopyInThePapersColours) {
  const cv::Mat bgr(120, 160, CV_8UC3, cv::Scalar(128, 128, 128));
  const GraspRect best{80, 60, 0, 60, 20, 0.9};
  const cv::Mat out = DrawOverlay(bgr, {MakeLabelled(GraspRect{40, 40, 0.5, 30, 10, 1})}, {best});
  EXPECT_EQ(cv::countNonZero(bgr.reshape(1) != 128), 0);  // the input is left alone
  ASSERT_EQ(out.size(), bgr.size());
  EXPECT_GT(Changed(out, bgr), 50);
  // The best grasp at theta 0: its opening edges (along x) green, its plate edges (left and right ends) red.
  const cv::Vec3b top = out.at<cv::Vec3b>(50, 80), left = out.at<cv::Vec3b>(60, 50);
  EXPECT_GT(top[1], top[2]) << "opening edge should be green";
  EXPECT_GT(left[2], left[1]) << "plate edge should be red";
  // Without marking the best, nothing is green or red there.
  const cv::Mat plain = DrawOverlay(bgr, {}, {best}, false);
  const cv::Vec3b p = plain.at<cv::Vec3b>(50, 80);
  EXPECT_FALSE(p[1] > p[2] + 50 && p[1] > p[0] + 50);
}

TEST(Overlay, DrawRectTouchesTheCorners) {
  cv::Mat img(50, 50, CV_8UC3, cv::Scalar(0, 0, 0));
  const Corners c = ToCorners(GraspRect{25, 25, 0, 20, 10, 1});
  DrawRect(img, c, cv::Scalar(0, 255, 0), cv::Scalar(0, 0, 255), 1);
  EXPECT_GT(cv::countNonZero(img.reshape(1)), 0);
  EXPECT_EQ(img.at<cv::Vec3b>(25, 25), cv::Vec3b(0, 0, 0));  // the inside stays empty
}

TEST(Overlay, ColorizeDepthKeepsHolesBlack) {
  cv::Mat d(10, 10, CV_32F, cv::Scalar(0.5f));
  d.at<float>(2, 3) = 0;
  d.at<float>(7, 7) = 0.9f;
  const cv::Mat c = ColorizeDepth(d);
  ASSERT_EQ(c.type(), CV_8UC3);
  EXPECT_EQ(c.at<cv::Vec3b>(2, 3), cv::Vec3b(0, 0, 0));
  EXPECT_NE(c.at<cv::Vec3b>(7, 7), c.at<cv::Vec3b>(0, 0));  // near and far differ
}

}  // namespace
}  // namespace grasp
